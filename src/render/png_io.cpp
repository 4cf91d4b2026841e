#include "render/png_io.hpp"

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include <png.h>

#include "core/error.hpp"

namespace breaksim::render {
namespace {

struct WriteSink {
  std::vector<std::uint8_t>* out;
};

void sink_write(png_structp png, png_bytep data, png_size_t n) {
  auto* s = static_cast<WriteSink*>(png_get_io_ptr(png));
  s->out->insert(s->out->end(), data, data + n);
}
void sink_flush(png_structp) {}

// Only plain C data lives in this function, so that longjmp from libpng's error handler is safe.
bool encode_raw(const std::uint8_t* rgb, int w, int h, int level, WriteSink* sink, png_bytep* rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, sink, sink_write, sink_flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, level);
  // Rendered frames have large flat areas: the Sub and Up filters compress them well and cheaply.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, level <= 3 ? (PNG_FILTER_SUB | PNG_FILTER_UP) : PNG_ALL_FILTERS);
  for (int y = 0; y < h; ++y) rows[y] = const_cast<png_bytep>(rgb + 3 * static_cast<std::size_t>(y) * w);
  png_set_rows(png, info, rows);
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& img, int compression) {
  if (img.width <= 0 || img.height <= 0 || img.pixels.size() != 3 * static_cast<std::size_t>(img.width) * img.height)
    throw std::invalid_argument("encode_png: image size and pixel buffer disagree");
  if (compression < 0 || compression > 9) throw InputError("PNG compression level must be 0..9");
  std::vector<std::uint8_t> out;
  out.reserve(img.pixels.size() / 4);
  WriteSink sink{&out};
  std::vector<png_bytep> rows(img.height);
  if (!encode_raw(img.pixels.data(), img.width, img.height, compression, &sink, rows.data()))
    throw std::runtime_error("libpng failed to encode a " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                             " image");
  return out;
}

void write_png(const std::filesystem::path& path, const Image& img, int compression) {
  const std::vector<std::uint8_t> data = encode_png(img, compression);
  const std::filesystem::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path.string() + ": cannot write (" + std::strerror(errno) + ")");
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw InputError(path.string() + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(path.string() + ": cannot rename into place (" + ec.message() + ")");
  }
}

Image read_png(const std::filesystem::path& path) {
  png_image im;
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str()))
    throw InputError(path.string() + ": cannot read PNG (" + im.message + ")");
  im.format = PNG_FORMAT_RGB;
  Image img(static_cast<int>(im.width), static_cast<int>(im.height));
  if (!png_image_finish_read(&im, nullptr, img.pixels.data(), 0, nullptr)) {
    const std::string msg = im.message;
    png_image_free(&im);
    throw InputError(path.string() + ": cannot decode PNG (" + msg + ")");
  }
  return img;
}

}  // namespace breaksim::render
