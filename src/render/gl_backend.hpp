#pragma once
/// \file The drawing half of the renderer: an off-screen OpenGL 3.3 core-profile context
/// (OSMesa, software rasteriser; no window, no GPU). No GL or OSMesa type appears here.
#include <cstddef>
#include <memory>
#include <string>

#include "render/image.hpp"
#include "render/scene_builder.hpp"

namespace breaksim::render {

/// Draws RenderScenes into images. Owns one OSMesa context and its colour/depth buffers.
/// Not thread-safe: use one renderer per thread (each call makes its context current).
class GlRenderer {
public:
  /// Creates the context for images of width x height px (each 16..8192), drawn at
  /// `supersample` (1..4) times that size and averaged down. Throws std::runtime_error if OSMesa
  /// cannot create a core-profile 3.3+ context.
  GlRenderer(int width, int height, int supersample = 1);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  /// Draws the meshes (flat shading: directional light + ambient, darkened polygon edges),
  /// reads the buffer back (flipped to top-down rows) and draws the overlay (legend, colour
  /// bar, annotations) on it. The scene's size and supersampling must equal the renderer's
  /// (else std::invalid_argument).
  Image render(const RenderScene& scene);

  /// Draws only the 3D part into the context (no read-back, no overlay): for timing.
  void draw(const RenderScene& scene);

  int width() const;
  int height() const;
  /// GL_RENDERER and GL_VERSION strings of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) / 4.5 (Core Profile) Mesa 22.3.6".
  std::string description() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Makes glibc's allocator keep up to `bytes` of freed memory at the top of the heap instead of
/// returning it to the system after every free (mallopt M_TRIM_THRESHOLD), and serve blocks up
/// to min(bytes, 256 MB) from the heap rather than from fresh mmaps (M_MMAP_THRESHOLD).
/// llvmpipe allocates and frees tens of MB per frame; where page faults are slow (virtual
/// machines) the default trimming makes every frame fault that memory in again (on the
/// development VM it halved the drawing time of 468k triangles; README, Speed).
/// Process-wide; FrameWriter calls it unless told not to.
void retain_freed_memory(std::size_t bytes = std::size_t(1) << 30);

/// Draws the overlay (rects, then texts) of a scene onto an image (pure CPU).
void draw_overlay(Image& img, const Overlay& overlay);

}  // namespace breaksim::render
