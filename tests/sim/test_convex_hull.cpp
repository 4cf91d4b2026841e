#include <gtest/gtest.h>

#include <random>

#include "core/error.hpp"
#include "sim/convex_hull.hpp"

namespace breaksim::sim {

TEST(ConvexHull, CubeFromCornersAndInteriorPoints) {
  std::vector<Vec3> pts;
  for (const Vec3& v : make_box(Vec3(1e-3, 2e-3, 3e-3)).vertices) pts.push_back(v);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.9e-3, 0.9e-3);
  for (int i = 0; i < 50; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const ConvexPolyhedron h = convex_hull(pts);
  EXPECT_EQ(check_convex_polyhedron(h), "");
  EXPECT_EQ(h.vertices.size(), 8u);
  EXPECT_NEAR(mass_properties(h).volume, 48e-9, 1e-20);
}

TEST(ConvexHull, SimplifiedHullIsInsideAndSmall) {
  std::vector<Vec3> pts;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 400; ++i) pts.push_back(Vec3(n(rng), n(rng), n(rng)).normalized() * 2e-3);
  const ConvexPolyhedron h = convex_hull(pts);
  const ConvexPolyhedron s = simplify_hull(h, 32);
  EXPECT_EQ(check_convex_polyhedron(s), "");
  EXPECT_LE(s.vertices.size(), 32u);
  EXPECT_LT(mass_properties(s).volume, mass_properties(h).volume);
  EXPECT_GT(mass_properties(s).volume, 0.7 * mass_properties(h).volume);
}

TEST(ConvexHull, RejectsDegenerateInput) {
  EXPECT_THROW(convex_hull({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)}), InputError);
  EXPECT_THROW(convex_hull({Vec3(0, 0, 0), Vec3(1, 0, 0)}), InputError);
}

}  // namespace breaksim::sim
