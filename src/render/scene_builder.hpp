#pragma once
/// \file The pure half of the renderer: a Snapshot becomes triangle meshes with flat normals and
/// per-vertex colours, a camera, a light, a legend and 2D annotations. No GL, no files.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "render/settings.hpp"
#include "render/snapshot.hpp"

namespace breaksim::render {

/// One vertex of an unshared (flat-shaded) triangle, laid out for direct upload (32 bytes).
struct Vertex {
  std::array<float, 3> position;      ///< world position (unit: m)
  std::array<float, 3> normal;        ///< outward unit normal of the face (world)
  std::array<std::uint8_t, 4> color;  ///< RGBA, 8-bit sRGB (alpha 255)
  /// Edge coordinates: component k is 255 on vertex k and 0 on the other two, except that it is
  /// 255 on all three when the triangle edge opposite vertex k is interior to a polygonal face
  /// (a fan diagonal), so that only the polyhedron's real edges are darkened.
  std::array<std::uint8_t, 4> edge;
};
static_assert(sizeof(Vertex) == 32);

/// Triangles of one body or of the anvil: a range of RenderScene::vertices (3 consecutive
/// vertices per triangle, CCW seen from outside).
struct Mesh {
  /// A body of the snapshot, or the anvil.
  enum class Kind { Body, Anvil };
  Kind kind = Kind::Body;
  std::int64_t body_id = -1;     ///< BodyState::id, or -1 for the anvil
  std::size_t first_vertex = 0;  ///< index of its first vertex in RenderScene::vertices
  std::size_t vertex_count = 0;  ///< 3 x number of triangles
  std::size_t triangle_count() const { return vertex_count / 3; }
};

/// A pinhole camera with OpenGL conventions (right-handed view space, looking down -z; clip
/// space depth in [-1, 1]).
struct Camera {
  Vec3 position = Vec3::Zero();                              ///< eye (unit: m)
  Vec3 target = Vec3::Zero();                                ///< point looked at (unit: m)
  Vec3 up = Vec3::UnitZ();                                   ///< world up used to orient the image
  double fov_y = 0.0;                                        ///< vertical field of view (unit: rad)
  double aspect = 1.0;                                       ///< width / height
  double near_plane = 0.0;                                   ///< distance to the near clipping plane (unit: m)
  double far_plane = 0.0;                                    ///< distance to the far clipping plane (unit: m)
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        ///< world -> view (unit: m -> m)
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  ///< view -> clip
};

/// A directional light.
struct Light {
  Vec3 direction_view = Vec3::UnitZ();   ///< towards the light, camera frame, unit length
  Vec3 direction_world = Vec3::UnitZ();  ///< the same direction in the world frame
  double ambient = 0.3;                  ///< ambient fraction (dimensionless)
};

/// What the colours mean.
struct Legend {
  /// None: no legend; Discrete: swatches (parent, generation); Continuous: a colour bar (size, energy).
  enum class Kind { None, Discrete, Continuous };
  /// One swatch, or one labelled tick of the colour bar.
  struct Entry {
    std::string label;
    Rgb8 color;
  };
  Kind kind = Kind::None;
  std::string title;            ///< e.g. "sieve size (mm)"
  std::vector<Entry> entries;   ///< Discrete: one swatch each; Continuous: ticks from min (first) to max (last)
  double min = 0.0, max = 0.0;  ///< Continuous: range of the quantity (its SI unit)
  std::string unit;             ///< Continuous: SI unit of min/max ("m", "J/kg")
};

/// 2D overlay primitives in pixels, origin at the top-left corner, y down.
/// A filled rectangle (unit: px).
struct OverlayRect {
  int x = 0, y = 0, w = 0, h = 0;
  Rgb8 color;
};
/// One line of text in the embedded 5 x 7 font.
struct OverlayText {
  int x = 0, y = 0;  ///< top-left corner of the first glyph (unit: px)
  std::string text;  ///< printable ASCII
  Rgb8 color;
  int scale = 1;  ///< glyph pixel size: each glyph is 5 x 7 cells of scale x scale px
};
/// What is drawn over the 3D image: legend, colour bar, annotations, scale bar.
struct Overlay {
  std::vector<OverlayRect> rects;  ///< drawn first, in order
  std::vector<OverlayText> texts;  ///< drawn over the rects
};

/// Everything a backend needs to draw one frame.
struct RenderScene {
  int width = 0, height = 0;  ///< image size (unit: px)
  int supersample = 1;        ///< drawn at supersample x (width, height), then averaged down
  Rgb8 background;
  /// Every triangle vertex of the frame, in one buffer (one upload, no per-body allocation).
  std::vector<Vertex> vertices;
  std::vector<Mesh> meshes;  ///< bodies in snapshot order, then the anvil (if any)
  Camera camera;
  Light light;
  double edge_width = 0.0;      ///< (unit: px)
  double edge_darkening = 0.0;  ///< (dimensionless)
  Legend legend;
  std::vector<std::string> annotations;  ///< the annotation lines, as drawn
  double scale_bar_length = 0.0;         ///< length the scale bar shows, at the target's depth (unit: m); 0 = none
  Overlay overlay;                       ///< legend, annotations and scale bar laid out in pixels
  std::size_t triangle_count() const { return vertices.size() / 3; }
  /// The vertices of mesh i.
  std::span<const Vertex> mesh_vertices(std::size_t i) const {
    return {vertices.data() + meshes[i].first_vertex, meshes[i].vertex_count};
  }
};

/// Builds the scene. Throws InputError on invalid settings or a malformed body (index out of
/// range, face with < 3 vertices, non-finite pose or vertex), naming the body id.
RenderScene build_scene(const Snapshot& snap, const RenderSettings& settings);
/// The same, into an existing scene whose buffers are reused (no allocation once they are large
/// enough): what a frame loop should call.
void build_scene(const Snapshot& snap, const RenderSettings& settings, RenderScene& out);

/// Camera for a snapshot (the part of build_scene that places it).
Camera make_camera(const Snapshot& snap, const RenderSettings& settings);

/// Perceptual colormap (viridis, 11-point table, linear in between); t clamped to [0, 1].
Rgb8 viridis(double t);
/// Stable colour of a parent particle id: golden-ratio hue sequence, so consecutive ids differ.
Rgb8 parent_color(std::int64_t id);
/// Neutral grey of the anvil.
inline constexpr Rgb8 kAnvilColor{150, 150, 150};

/// "t = 0.10 ms" style label of a time (unit: s).
std::string format_time(double t);
/// "5 mm" style label of a length (unit: m).
std::string format_length(double L);
/// Largest 1, 2 or 5 x 10^k not above `L` (L > 0, unit: m).
double nice_length_below(double L);

}  // namespace breaksim::render
