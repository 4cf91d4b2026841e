// Scene builder: meshes, colours, legend and camera, without GL.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include <Eigen/Geometry>

#include "core/error.hpp"
#include "render/demo_scene.hpp"
#include "render/image.hpp"
#include "render/scene_builder.hpp"

namespace breaksim::render {
namespace {

BodyState cube_body(std::int64_t id, std::int64_t parent, double edge, const Vec3& at) {
  BodyState b;
  b.id = id;
  b.parent_id = parent;
  b.shape = make_box(Vec3::Constant(edge / 2));
  b.translation = at;
  b.sieve_size = edge;
  return b;
}

Snapshot one_cube_on_anvil() {
  Snapshot s;
  s.bodies.push_back(cube_body(7, -1, 5e-3, Vec3(0, 0, 10e-3)));
  s.anvil = AnvilState{};
  return s;
}

RenderSettings quiet() {
  RenderSettings st;
  st.annotations = false;
  st.legend = false;
  return st;
}

double lightness(Rgb8 c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }
Rgb8 rgb(const Vertex& v) { return {v.color[0], v.color[1], v.color[2]}; }

TEST(SceneBuilder, CubeGivesTwelveUnsharedTrianglesPlusAnvil) {
  const RenderScene sc = build_scene(one_cube_on_anvil(), quiet());
  ASSERT_EQ(sc.meshes.size(), 2u);
  const Mesh& cube = sc.meshes[0];
  const auto cv = sc.mesh_vertices(0);
  EXPECT_EQ(cube.kind, Mesh::Kind::Body);
  EXPECT_EQ(cube.body_id, 7);
  EXPECT_EQ(cube.triangle_count(), 12u);
  EXPECT_EQ(cube.vertex_count, 36u);
  EXPECT_EQ(sc.meshes[1].kind, Mesh::Kind::Anvil);
  EXPECT_EQ(sc.meshes[1].triangle_count(), 12u);
  EXPECT_EQ(sc.triangle_count(), 24u);
  // Flat normals: unit, outward, equal on the three vertices of a triangle, axis-aligned for a cube.
  const Vec3 centre(0, 0, 10e-3);
  for (std::size_t t = 0; t < 12; ++t) {
    const Vertex& a = cv[3 * t];
    const Eigen::Vector3f n(a.normal[0], a.normal[1], a.normal[2]);
    EXPECT_NEAR(n.norm(), 1.0f, 1e-6f);
    EXPECT_NEAR(n.cwiseAbs().maxCoeff(), 1.0f, 1e-6f);
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = cv[3 * t + k];
      EXPECT_EQ(v.normal, a.normal);
      const Vec3 p(v.position[0], v.position[1], v.position[2]);
      EXPECT_GT((p - centre).dot(n.cast<double>()), 0.0);
    }
    // Counter-clockwise from outside: the winding agrees with the normal.
    auto P = [&](int k) { return Vec3(cv[3 * t + k].position[0], cv[3 * t + k].position[1], cv[3 * t + k].position[2]); };
    EXPECT_GT((P(1) - P(0)).cross(P(2) - P(0)).dot(n.cast<double>()), 0.0);
  }
}

TEST(SceneBuilder, OnlyRealPolygonEdgesAreMarked) {
  const RenderScene sc = build_scene(one_cube_on_anvil(), quiet());
  // Each square face is two triangles sharing one hidden diagonal: in every triangle exactly one
  // edge coordinate is 255 on all three vertices.
  for (std::size_t t = 0; t < 12; ++t) {
    int hidden = 0;
    for (int e = 0; e < 3; ++e) {
      bool all = true;
      for (int k = 0; k < 3; ++k) all = all && sc.mesh_vertices(0)[3 * t + k].edge[e] == 255;
      hidden += all;
      EXPECT_EQ(sc.mesh_vertices(0)[3 * t + e].edge[e], 255);
    }
    EXPECT_EQ(hidden, 1);
  }
}

TEST(SceneBuilder, ParentColoursAreStableAndAnvilIsGrey) {
  Snapshot s;
  s.anvil = AnvilState{};
  for (int i = 0; i < 6; ++i) s.bodies.push_back(cube_body(100 + i, i % 3, 2e-3, Vec3(3e-3 * i, 0, 5e-3)));
  const RenderScene sc = build_scene(s, quiet());
  for (int i = 0; i < 6; ++i) {
    const Rgb8 c = rgb(sc.mesh_vertices(i)[0]);
    for (const Vertex& v : sc.mesh_vertices(i)) EXPECT_EQ(rgb(v), c);
    EXPECT_EQ(c, rgb(sc.mesh_vertices(i % 3)[0])) << "same parent, same colour";
    EXPECT_EQ(c, parent_color(i % 3));
  }
  EXPECT_FALSE(rgb(sc.mesh_vertices(0)[0]) == rgb(sc.mesh_vertices(1)[0]));
  for (const Vertex& v : sc.mesh_vertices(sc.meshes.size() - 1)) EXPECT_EQ(rgb(v), kAnvilColor);
  // The same snapshot gives the same colours again; the legend lists the three parents.
  const RenderScene again = build_scene(s, quiet());
  EXPECT_EQ(rgb(again.mesh_vertices(4)[0]), rgb(sc.mesh_vertices(4)[0]));
  ASSERT_EQ(sc.legend.kind, Legend::Kind::Discrete);
  ASSERT_EQ(sc.legend.entries.size(), 3u);
  EXPECT_EQ(sc.legend.entries[1].color, parent_color(1));
}

TEST(SceneBuilder, OriginalParticleIsColouredByItsOwnId) {
  Snapshot s;
  s.bodies.push_back(cube_body(42, -1, 2e-3, Vec3::Zero()));
  s.bodies.push_back(cube_body(43, 42, 1e-3, Vec3(4e-3, 0, 0)));
  const RenderScene sc = build_scene(s, quiet());
  EXPECT_EQ(rgb(sc.mesh_vertices(0)[0]), parent_color(42));
  EXPECT_EQ(rgb(sc.mesh_vertices(1)[0]), parent_color(42));
}

TEST(SceneBuilder, ConsecutiveParentIdsGetDistinctColours) {
  std::set<std::tuple<int, int, int>> seen;
  for (int id = 0; id < 24; ++id) {
    const Rgb8 c = parent_color(id);
    seen.insert({c.r, c.g, c.b});
  }
  EXPECT_EQ(seen.size(), 24u);
}

TEST(SceneBuilder, SizeModeIsMonotoneInSize) {
  Snapshot s;
  for (int i = 0; i < 8; ++i) s.bodies.push_back(cube_body(i, 0, 0.5e-3 * (i + 1), Vec3(6e-3 * i, 0, 0)));
  RenderSettings st = quiet();
  st.color_mode = ColorMode::Size;
  const RenderScene sc = build_scene(s, st);
  for (int i = 1; i < 8; ++i) EXPECT_GT(lightness(rgb(sc.mesh_vertices(i)[0])), lightness(rgb(sc.mesh_vertices(i - 1)[0])));
  EXPECT_EQ(rgb(sc.mesh_vertices(0)[0]), viridis(0.0));
  EXPECT_EQ(rgb(sc.mesh_vertices(7)[0]), viridis(1.0));
  EXPECT_EQ(sc.legend.kind, Legend::Kind::Continuous);
  EXPECT_DOUBLE_EQ(sc.legend.min, 0.5e-3);
  EXPECT_DOUBLE_EQ(sc.legend.max, 4e-3);
  EXPECT_EQ(sc.legend.unit, "m");
  // A fixed range: the colour of a body no longer depends on the others.
  st.color_min = 0.25e-3;
  st.color_max = 16e-3;
  const RenderScene fixed = build_scene(s, st);
  EXPECT_EQ(rgb(fixed.mesh_vertices(0)[0]), viridis(std::log(2.0) / std::log(64.0)));
}

TEST(SceneBuilder, EnergyAndGenerationModes) {
  Snapshot s;
  for (int i = 0; i < 4; ++i) {
    BodyState b = cube_body(i, 0, 1e-3, Vec3(3e-3 * i, 0, 0));
    b.absorbed_energy = 100.0 * i;
    b.generation = i % 2;
    s.bodies.push_back(b);
  }
  RenderSettings st = quiet();
  st.color_mode = ColorMode::Energy;
  RenderScene sc = build_scene(s, st);
  EXPECT_EQ(rgb(sc.mesh_vertices(0)[0]), viridis(0.0));
  EXPECT_EQ(rgb(sc.mesh_vertices(2)[0]), viridis(2.0 / 3.0));
  EXPECT_EQ(sc.legend.unit, "J/kg");
  EXPECT_DOUBLE_EQ(sc.legend.max, 300.0);
  st.color_mode = ColorMode::Generation;
  sc = build_scene(s, st);
  EXPECT_EQ(rgb(sc.mesh_vertices(1)[0]), viridis(1.0));
  EXPECT_EQ(rgb(sc.mesh_vertices(2)[0]), viridis(0.0));
  ASSERT_EQ(sc.legend.entries.size(), 2u);
  EXPECT_EQ(sc.legend.entries[1].label, "1");
}

// Signed distances of a point to the six frustum planes of clip = P V (Gribb & Hartmann).
std::array<double, 6> frustum_distances(const Camera& c, const Vec3& p) {
  const Eigen::Matrix4d M = c.projection * c.view;
  std::array<double, 6> d{};
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector4d plane = M.row(3).transpose() + (i % 2 ? -1.0 : 1.0) * M.row(i / 2).transpose();
    d[i] = (plane.head<3>().dot(p) + plane[3]) / plane.head<3>().norm();
  }
  return d;
}

TEST(SceneBuilder, AutoCameraFramesEveryBodyAndTheAnvilTop) {
  for (std::uint64_t seed : {1, 2, 3}) {
    DemoSceneOptions o;
    o.fragments = 80;
    o.seed = seed;
    const Snapshot s = make_demo_snapshot(o);
    for (double az : {0.0, 0.6, 2.5}) {
      for (auto [w, h] : {std::pair{1280, 720}, std::pair{400, 800}}) {
        RenderSettings st;
        st.width = w, st.height = h, st.auto_azimuth = az;
        const Camera c = build_scene(s, st).camera;
        for (const BodyState& b : s.bodies) {
          Vec3 lo = Vec3::Constant(1e9), hi = -lo;
          for (const Vec3& v : b.shape.vertices) {
            lo = lo.cwiseMin(b.rotation * v + b.translation);
            hi = hi.cwiseMax(b.rotation * v + b.translation);
          }
          const Vec3 ctr = 0.5 * (lo + hi);
          double r = 0;
          for (const Vec3& v : b.shape.vertices) r = std::max(r, (b.rotation * v + b.translation - ctr).norm());
          for (double d : frustum_distances(c, ctr)) EXPECT_GE(d, r * (1 - 1e-9)) << "body " << b.id;
        }
        const AnvilState& a = *s.anvil;
        for (double x : {-1.0, 1.0})
          for (double y : {-1.0, 1.0}) {
            const Vec3 corner = a.translation + Vec3(x * a.half_extents.x(), y * a.half_extents.y(), a.half_extents.z());
            for (double d : frustum_distances(c, corner)) EXPECT_GE(d, 0.0);
          }
        // Elevated: the eye is above the scene's centre.
        EXPECT_GT(c.position.z(), c.target.z());
      }
    }
  }
}

TEST(SceneBuilder, ExplicitCameraIsUsedAsGiven) {
  RenderSettings st = quiet();
  st.camera_mode = CameraMode::Explicit;
  st.camera_position = Vec3(0, -0.2, 0.05);
  st.camera_target = Vec3(0, 0, 0.01);
  st.fov_y = 0.5;
  const Camera c = build_scene(one_cube_on_anvil(), st).camera;
  EXPECT_EQ(c.position, st.camera_position);
  EXPECT_EQ(c.target, st.camera_target);
  EXPECT_DOUBLE_EQ(c.fov_y, 0.5);
  const Eigen::Vector4d t = c.view * Eigen::Vector4d(0, 0, 0.01, 1);  // target on the -z axis of view space
  EXPECT_NEAR(t.x(), 0, 1e-12);
  EXPECT_NEAR(t.y(), 0, 1e-12);
  EXPECT_NEAR(t.z(), -(st.camera_position - st.camera_target).norm(), 1e-12);
}

TEST(SceneBuilder, AnnotationsAndScaleBar) {
  Snapshot s = one_cube_on_anvil();
  s.time = 1.0e-4;
  s.fines_count = 12;
  s.fines_mass = 3.4e-4;
  RenderSettings st;
  const RenderScene sc = build_scene(s, st);
  ASSERT_EQ(sc.annotations.size(), 3u);
  EXPECT_EQ(sc.annotations[0], "t = 0.10 ms");
  EXPECT_EQ(sc.annotations[1], "bodies: 1");
  EXPECT_EQ(sc.annotations[2], "fines: 12 (340 mg)");
  EXPECT_GT(sc.scale_bar_length, 0.0);
  EXPECT_EQ(sc.scale_bar_length, nice_length_below(sc.scale_bar_length));
  EXPECT_FALSE(sc.overlay.texts.empty());
  for (const OverlayText& t : sc.overlay.texts) {
    EXPECT_GE(t.x, 0);
    EXPECT_LE(t.x + text_width(t.text, t.scale), st.width) << t.text;
  }
}

TEST(SceneBuilder, Labels) {
  EXPECT_EQ(format_time(1.0e-4), "t = 0.10 ms");
  EXPECT_EQ(format_time(0.0), "t = 0.00 ms");
  EXPECT_EQ(format_time(2.5), "t = 2.500 s");
  EXPECT_EQ(format_length(5e-3), "5 mm");
  EXPECT_EQ(format_length(2e-4), "200 um");
  EXPECT_EQ(format_length(1.0), "1 m");
  EXPECT_DOUBLE_EQ(nice_length_below(7.3e-3), 5e-3);
  EXPECT_DOUBLE_EQ(nice_length_below(1.9e-3), 1e-3);
  EXPECT_DOUBLE_EQ(nice_length_below(2e-2), 2e-2);
}

TEST(SceneBuilder, BadInputIsAnInputError) {
  Snapshot s = one_cube_on_anvil();
  RenderSettings st;
  st.width = 0;
  EXPECT_THROW(build_scene(s, st), InputError);
  st = RenderSettings{};
  st.ambient = 1.5;
  EXPECT_THROW(build_scene(s, st), InputError);
  st = RenderSettings{};
  Snapshot bad = s;
  bad.bodies[0].shape.faces[0][0] = 99;
  EXPECT_THROW(build_scene(bad, st), InputError);
  bad = s;
  bad.bodies[0].translation.x() = std::nan("");
  EXPECT_THROW(build_scene(bad, st), InputError);
  bad = s;
  bad.bodies[0].sieve_size = 0;
  st.color_mode = ColorMode::Size;
  EXPECT_THROW(build_scene(bad, st), InputError);
  EXPECT_THROW(parse_color_mode("rainbow"), InputError);
  for (ColorMode m : {ColorMode::Parent, ColorMode::Generation, ColorMode::Size, ColorMode::Energy}) {
    RenderSettings ok;
    ok.color_mode = m;
    EXPECT_NO_THROW(build_scene(Snapshot{}, ok)) << "an empty snapshot in mode " << to_string(m);
    EXPECT_EQ(parse_color_mode(to_string(m)), m);
  }
  try {
    bad = s;
    bad.bodies[0].shape.faces[0][0] = 99;
    build_scene(bad, RenderSettings{});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("body 7"), std::string::npos) << e.what();
  }
}

TEST(DemoScene, CellsAreValidConvexPolyhedraLikeVoronoiCells) {
  double faces = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const ConvexPolyhedron p = random_cell(4e-3, 24, seed);
    EXPECT_EQ(check_convex_polyhedron(p), "") << "seed " << seed;
    faces += p.faces.size();
  }
  EXPECT_GT(faces / 50, 15.0);
  EXPECT_LT(faces / 50, 40.0);
  const Snapshot a = make_demo_snapshot({}), b = make_demo_snapshot({});
  ASSERT_EQ(a.bodies.size(), 60u);
  EXPECT_EQ(a.bodies[10].translation, b.bodies[10].translation) << "deterministic for a seed";
}

}  // namespace
}  // namespace breaksim::render
