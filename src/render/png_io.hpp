#pragma once
/// \file PNG encoding and decoding (libpng; never in this header).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "render/image.hpp"

namespace breaksim::render {

/// Encodes an RGB8 image as PNG in memory. `compression` is the zlib level 0..9 (0 = none,
/// 9 = smallest, slowest); the default 3 is a good speed/size trade-off for rendered frames.
/// Throws std::runtime_error if libpng fails.
std::vector<std::uint8_t> encode_png(const Image& img, int compression = 3);

/// Writes `img` to `path` as PNG, through a temporary sibling file and a rename, so that a
/// reader never sees a half-written file. Throws InputError if the file cannot be written.
void write_png(const std::filesystem::path& path, const Image& img, int compression = 3);

/// Reads a PNG (any bit depth and colour type; converted to RGB8, alpha dropped).
/// Throws InputError if the file is missing or not a valid PNG.
Image read_png(const std::filesystem::path& path);

}  // namespace breaksim::render
