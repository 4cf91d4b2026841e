// GL backend (OSMesa, llvmpipe): silhouettes against the projection, background, PNG round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/error.hpp"
#include "render/demo_scene.hpp"
#include "render/gl_backend.hpp"
#include "render/png_io.hpp"
#include "render/scene_builder.hpp"

namespace breaksim::render {
namespace {

namespace fs = std::filesystem;

constexpr int W = 320, H = 240;
constexpr double kFov = 30.0 * M_PI / 180.0;
constexpr double kEye = 5.0;  // camera at (0, -kEye, 0), looking at the origin, up +z

RenderSettings face_on() {
  RenderSettings st;
  st.width = W;
  st.height = H;
  st.annotations = false;
  st.legend = false;
  st.camera_mode = CameraMode::Explicit;
  st.camera_position = Vec3(0, -kEye, 0);
  st.camera_target = Vec3::Zero();
  st.fov_y = kFov;
  st.light_direction = Vec3(0, 0, 1);  // towards the viewer: a face-on face is lit fully
  st.edge_width = 0;
  st.background = {10, 20, 30};
  return st;
}

Snapshot unit_cube_at(const Vec3& centre) {
  Snapshot s;
  BodyState b;
  b.id = 3;
  b.shape = make_box(Vec3::Constant(0.5));  // edge 1 m
  b.translation = centre;
  b.sieve_size = 1.0;
  s.bodies.push_back(b);
  return s;
}

struct Silhouette {
  double area = 0, cx = 0, cy = 0;  // px; centre in image coordinates (x right, y down, pixel centres at +0.5)
};
Silhouette silhouette(const Image& img, Rgb8 bg) {
  Silhouette s;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (!(img.at(x, y) == bg)) s.area += 1, s.cx += x + 0.5, s.cy += y + 0.5;
  if (s.area > 0) s.cx /= s.area, s.cy /= s.area;
  return s;
}

TEST(GlBackend, ContextIsCoreProfileOnOSMesa) {
  GlRenderer r(W, H);
  const std::string d = r.description();
  EXPECT_NE(d.find("Core Profile"), std::string::npos) << d;
}

// Pinhole projection of the cube's 8 corners (independent of the renderer's matrices), their
// convex hull (monotone chain), and its area and centroid.
Silhouette projected_cube(const Vec3& c) {
  const double f = H / 2.0 / std::tan(kFov / 2);  // focal length (px)
  std::vector<Eigen::Vector2d> pts;
  for (double dx : {-0.5, 0.5})
    for (double dy : {-0.5, 0.5})
      for (double dz : {-0.5, 0.5}) {
        const Vec3 p = c + Vec3(dx, dy, dz);
        const double depth = p.y() + kEye;
        pts.emplace_back(W / 2.0 + f * p.x() / depth, H / 2.0 - f * p.z() / depth);
      }
  std::sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  Silhouette s;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    const double w = a.x() * b.y() - b.x() * a.y();
    s.area += w / 2;
    s.cx += (a.x() + b.x()) * w / 6;
    s.cy += (a.y() + b.y()) * w / 6;
  }
  s.cx /= s.area;
  s.cy /= s.area;
  s.area = std::abs(s.area);
  return s;
}

TEST(GlBackend, CubeSilhouetteMatchesTheProjection) {
  GlRenderer r(W, H);
  const RenderSettings st = face_on();
  for (const Vec3& c : {Vec3(0, 0, 0), Vec3(0.6, 0, 0.4), Vec3(-0.8, 1.0, -0.3)}) {
    const Image img = r.render(build_scene(unit_cube_at(c), st));
    const Silhouette got = silhouette(img, st.background), want = projected_cube(c);
    EXPECT_NEAR(got.area, want.area, 0.015 * want.area) << "cube at " << c.transpose();
    EXPECT_NEAR(got.cx, want.cx, 0.5);
    EXPECT_NEAR(got.cy, want.cy, 0.5) << "image rows must be top-down";
  }
  // Centred, only the front face is visible: a square of side f / depth, lit face-on, which
  // shows the body's own colour (light towards the viewer).
  const double side = H / 2.0 / std::tan(kFov / 2) / (kEye - 0.5);
  EXPECT_NEAR(projected_cube(Vec3::Zero()).area, side * side, 1e-9 * side * side);
  const Image img = r.render(build_scene(unit_cube_at(Vec3::Zero()), st));
  const Rgb8 mid = img.at(W / 2, H / 2), want = parent_color(3);
  EXPECT_NEAR(mid.r, want.r, 1);
  EXPECT_NEAR(mid.g, want.g, 1);
  EXPECT_NEAR(mid.b, want.b, 1);
}

TEST(GlBackend, SupersamplingKeepsTheSilhouetteAndSmoothsItsBorder) {
  RenderSettings st = face_on();
  st.supersample = 2;
  GlRenderer r(W, H, 2);
  const Vec3 c(0.03, 0, 0.02);  // off-centre by less than half an edge: only the front face shows
  const Image img = r.render(build_scene(unit_cube_at(c), st));
  ASSERT_EQ(img.width, W);
  ASSERT_EQ(img.height, H);
  // Coverage-weighted area: background 0, body colour 1, border pixels in between.
  const Rgb8 mid = img.at(static_cast<int>(projected_cube(c).cx), static_cast<int>(projected_cube(c).cy));
  double area = 0;
  int partial = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double cov = std::clamp((img.at(x, y).r - st.background.r) / double(mid.r - st.background.r), 0.0, 1.0);
      area += cov;
      partial += cov > 0.1 && cov < 0.9;
    }
  const Silhouette want = projected_cube(c);
  EXPECT_NEAR(area, want.area, 0.01 * want.area);
  EXPECT_GT(partial, 50) << "antialiased border";
  const Image empty = r.render(build_scene(Snapshot{}, st));
  for (int y = 0; y < H; y += 7)
    for (int x = 0; x < W; x += 7) ASSERT_EQ(empty.at(x, y), st.background);
  st.supersample = 1;
  EXPECT_THROW(r.render(build_scene(Snapshot{}, st)), std::invalid_argument);
}

TEST(GlBackend, AmbientOnlyFaceIsDarkened) {
  GlRenderer r(W, H);
  RenderSettings st = face_on();
  st.light_direction = Vec3(0, 0, -1);  // from behind: only the ambient term reaches the face
  st.ambient = 0.5;
  const Image img = r.render(build_scene(unit_cube_at(Vec3::Zero()), st));
  const Rgb8 mid = img.at(W / 2, H / 2), c = parent_color(3);
  EXPECT_NEAR(mid.g, 0.5 * c.g, 1.0);
}

TEST(GlBackend, EdgesAreDarkerThanTheFace) {
  GlRenderer r(W, H);
  RenderSettings st = face_on();
  st.edge_width = 3;
  st.edge_darkening = 0.5;
  const Image img = r.render(build_scene(unit_cube_at(Vec3::Zero()), st));
  const double f = H / 2.0 / std::tan(kFov / 2), half = 0.5 * f / (kEye - 0.5);
  const int left = static_cast<int>(std::ceil(W / 2.0 - half));  // first column inside the face
  const Rgb8 edge = img.at(left, H / 2), mid = img.at(W / 2, H / 2);
  EXPECT_LT(edge.g, 0.7 * mid.g);
  // The diagonal of the front face is hidden: a pixel on it keeps the face colour.
  const Rgb8 diag = img.at(W / 2 + static_cast<int>(half / 2), H / 2 - static_cast<int>(half / 2));
  EXPECT_NEAR(diag.g, mid.g, 1);
}

TEST(GlBackend, EmptySceneIsBackgroundEverywhere) {
  GlRenderer r(W, H);
  const RenderSettings st = face_on();
  const Image img = r.render(build_scene(Snapshot{}, st));
  ASSERT_EQ(img.width, W);
  ASSERT_EQ(img.height, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) ASSERT_EQ(img.at(x, y), st.background) << x << "," << y;
}

TEST(GlBackend, SceneOfAnotherSizeIsRejected) {
  GlRenderer r(W, H);
  RenderSettings st = face_on();
  st.width = 2 * W;
  EXPECT_THROW(r.render(build_scene(Snapshot{}, st)), std::invalid_argument);
}

TEST(GlBackend, OverlayIsDrawnOnTop) {
  GlRenderer r(W, H);
  RenderSettings st = face_on();
  st.annotations = true;
  const Image img = r.render(build_scene(Snapshot{}, st));
  // The time label at the top left is in dark ink.
  int dark = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 120; ++x) dark += img.at(x, y).g < 60 && !(img.at(x, y) == st.background);
  EXPECT_GT(dark, 20);
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("breaksim_test_render_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

TEST(PngIo, RoundTripKeepsSizeAndPixels) {
  TempDir tmp;
  GlRenderer r(W, H);
  RenderSettings st;
  st.width = W;
  st.height = H;
  DemoSceneOptions o;
  o.fragments = 30;
  const Image img = r.render(build_scene(make_demo_snapshot(o), st));
  for (int level : {0, 3, 9}) {
    const fs::path p = tmp.path / ("f" + std::to_string(level) + ".png");
    write_png(p, img, level);
    const Image back = read_png(p);
    EXPECT_EQ(back.width, W);
    EXPECT_EQ(back.height, H);
    EXPECT_EQ(back.pixels, img.pixels) << "level " << level;
  }
  for (const auto& e : fs::directory_iterator(tmp.path)) EXPECT_EQ(e.path().extension(), ".png") << "no temporary left";
}

TEST(PngIo, BadFilesAreInputErrors) {
  TempDir tmp;
  EXPECT_THROW(read_png(tmp.path / "missing.png"), InputError);
  std::ofstream(tmp.path / "junk.png") << "not a png";
  EXPECT_THROW(read_png(tmp.path / "junk.png"), InputError);
  EXPECT_THROW(write_png(tmp.path / "no" / "such" / "dir.png", Image(16, 16)), InputError);
}

}  // namespace
}  // namespace breaksim::render
