#include <gtest/gtest.h>

#include <Eigen/Geometry>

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

}  // namespace breaksim
