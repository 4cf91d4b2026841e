#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <random>

#include "core/geometry.hpp"

namespace breaksim {

TEST(Geometry, BoxMassPropertiesClosedForm) {
  const Vec3 h(0.5, 1.0, 1.5);  // edges 1, 2, 3
  const Vec3 t(3, -2, 7);
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const MassProperties mp = mass_properties(transformed(make_box(h), R, t));
  EXPECT_NEAR(mp.volume, 6.0, 1e-12);
  EXPECT_NEAR((mp.centroid - t).norm(), 0.0, 1e-12);
  // Box inertia per density: V/12 (b^2 + c^2) etc., in the body frame.
  Mat3 Ib = Mat3::Zero();
  Ib(0, 0) = 6.0 / 12 * (4 + 9);
  Ib(1, 1) = 6.0 / 12 * (1 + 9);
  Ib(2, 2) = 6.0 / 12 * (1 + 4);
  EXPECT_NEAR((mp.inertia_per_density - R * Ib * R.transpose()).norm(), 0.0, 1e-11);
}

TEST(Geometry, SieveSizeOfBoxIsMiddleEdge) {
  const Mat3 R = Eigen::AngleAxisd(1.1, Vec3(-1, 2, 0.5).normalized()).toRotationMatrix();
  const auto p = transformed(make_box(Vec3(0.5, 1.0, 1.5)), R, Vec3(1, 1, 1));
  EXPECT_NEAR(sieve_size(p), 2.0, 1e-9);
  const Vec3 e = principal_box_extents(p);
  EXPECT_NEAR(e[0], 3.0, 1e-9);
  EXPECT_NEAR(e[2], 1.0, 1e-9);
}

TEST(Geometry, SieveSizeOfACubeAtAnyOrientation) {
  // A cube's inertia is isotropic: its principal axes are arbitrary, its box is not.
  for (double angle : {0.0, 0.3, 0.9, 2.1}) {
    const Mat3 R = Eigen::AngleAxisd(angle, Vec3(1, -2, 0.7).normalized()).toRotationMatrix();
    const auto p = transformed(make_box(Vec3::Constant(5e-3)), R, Vec3(0.1, 0, 0));
    EXPECT_NEAR(sieve_size(p), 10e-3, 1e-12) << angle;
    EXPECT_NEAR(principal_box_extents(p)[0], 10e-3, 1e-12) << angle;
  }
}

TEST(Geometry, ConvexityCheck) {
  auto b = make_box(Vec3(1, 1, 1));
  EXPECT_EQ(check_convex_polyhedron(b), "");
  auto open = b;
  open.faces.pop_back();
  EXPECT_NE(check_convex_polyhedron(open), "");
  auto flipped = b;
  std::reverse(flipped.faces[0].begin(), flipped.faces[0].end());
  EXPECT_NE(check_convex_polyhedron(flipped), "");
  auto dent = b;
  dent.vertices[7] = Vec3(0.2, 0.2, 0.2);  // pushes a corner inward: faces no longer planar/convex
  EXPECT_NE(check_convex_polyhedron(dent), "");
  auto flat = make_box(Vec3(1, 1, 0));
  EXPECT_NE(check_convex_polyhedron(flat), "");
}

namespace {
// A closed convex UV ellipsoid: 2 poles + (nlat - 1) rings of nlon vertices, planar quads.
ConvexPolyhedron uv_ellipsoid(int nlat, int nlon) {
  ConvexPolyhedron p;
  p.vertices.emplace_back(0, 0, 1);
  for (int i = 1; i < nlat; ++i) {
    const double t = M_PI * i / nlat;
    for (int j = 0; j < nlon; ++j) {
      const double f = 2 * M_PI * j / nlon;
      p.vertices.emplace_back(1.3 * std::sin(t) * std::cos(f), 0.9 * std::sin(t) * std::sin(f), std::cos(t));
    }
  }
  p.vertices.emplace_back(0, 0, -1);
  auto idx = [&](int i, int j) { return 1 + (i - 1) * nlon + (j % nlon); };
  const int south = static_cast<int>(p.vertices.size()) - 1;
  for (int j = 0; j < nlon; ++j) p.faces.push_back({0, idx(1, j), idx(1, j + 1)});
  for (int i = 1; i < nlat - 1; ++i)
    for (int j = 0; j < nlon; ++j) p.faces.push_back({idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)});
  for (int j = 0; j < nlon; ++j) p.faces.push_back({south, idx(nlat - 1, j + 1), idx(nlat - 1, j)});
  return p;
}
}  // namespace

// The sanitizer build runs about 10 times slower (measured: this test 40 s against 4.5 s in
// Release on the shared machine); its time bounds are scaled, not dropped.
#if defined(__SANITIZE_ADDRESS__)
constexpr double kSlowdown = 10.0;
#else
constexpr double kSlowdown = 1.0;
#endif

TEST(Geometry, ConvexityCheckOfA200kVertexMeshIsFast) {
  const ConvexPolyhedron p = uv_ellipsoid(448, 448);  // 200,258 vertices
  ASSERT_GT(p.vertices.size(), 200000u);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(check_convex_polyhedron(p, 1e-6), "");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, 10.0 * kSlowdown);  // faces x vertices would be 4e10 operations (minutes)
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_GT(sieve_size(p), 0.0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count(), 10.0 * kSlowdown);
  // A dent: one vertex pushed inwards (its quads are no longer planar, its edges concave).
  ConvexPolyhedron d = p;
  d.vertices[1000] *= 0.9;
  EXPECT_NE(check_convex_polyhedron(d, 1e-6), "");
}

TEST(Geometry, TwoSeparateBoxesAreNotOneConvexBody) {
  ConvexPolyhedron a = make_box(Vec3(1, 1, 1)), b = transformed(make_box(Vec3(1, 1, 1)), Mat3::Identity(), Vec3(5, 0, 0));
  const int n = static_cast<int>(a.vertices.size());
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto f : b.faces) {
    for (int& i : f) i += n;
    a.faces.push_back(f);
  }
  EXPECT_NE(check_convex_polyhedron(a), "");
}

TEST(Geometry, SieveSizeOfACornerTetrahedronDoesNotDependOnOrientation) {
  // Two equal principal moments: the principal axes are arbitrary, the sieve size must not be.
  ConvexPolyhedron t;
  t.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  t.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  ASSERT_EQ(check_convex_polyhedron(t), "");
  const double ref = sieve_size(t);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    EXPECT_NEAR(sieve_size(transformed(t, q.normalized().toRotationMatrix(), Vec3(0.1, 0.2, 0.3))), ref, 1e-12 * ref) << k;
  }
}

}  // namespace breaksim
