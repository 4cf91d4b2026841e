// The fragmenter's internal pieces tested directly (src/fragmenter/internal/region.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/size_distribution.hpp"
#include "fragmenter/internal/region.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"

namespace breaksim::fragmenter::detail {
namespace {

TEST(Region, FacePlanesOfACubeAndInside) {
  const ConvexPolyhedron cube = make_box(Vec3(0.5, 0.5, 0.5));
  const std::vector<Plane> planes = face_planes(cube);
  ASSERT_EQ(planes.size(), 6u);  // one per face, however the faces are triangulated
  for (const Plane& p : planes) {
    EXPECT_NEAR(p.n.norm(), 1.0, 1e-12);
    EXPECT_NEAR(p.d, 0.5, 1e-12);  // outward normal, n . x <= 0.5 inside
  }
  Vec3 c;
  const Region r = region_of_cell(cube, c);
  EXPECT_NEAR(r.volume, 1.0, 1e-12);
  EXPECT_LT(c.norm(), 1e-12);
  EXPECT_TRUE(inside(r, Vec3(0.49, 0, 0), 0.0));
  EXPECT_FALSE(inside(r, Vec3(0.49, 0, 0), 0.02));  // within the inset of a face
  EXPECT_FALSE(inside(r, Vec3(0, 0.51, 0), 0.0));
  // An inward-oriented cell is turned outward: positive volume, the same planes.
  ConvexPolyhedron inward = cube;
  for (auto& f : inward.faces) std::reverse(f.begin(), f.end());
  const Region ri = region_of_cell(inward, c);
  EXPECT_NEAR(ri.volume, 1.0, 1e-12);
  EXPECT_EQ(ri.planes.size(), 6u);
  EXPECT_TRUE(inside(ri, Vec3(0.3, -0.3, 0.3), 0.0));
}

TEST(Region, SeedChecksKeepVoroFromExit) {
  Vec3 c;
  const Region r = region_of_cell(make_box(Vec3(0.5, 0.5, 0.5)), c);
  EXPECT_NO_THROW(check_seeds(r, {Vec3(0.1, 0, 0), Vec3(-0.1, 0, 0)}));
  EXPECT_THROW(check_seeds(r, {}), InputError);
  EXPECT_THROW(check_seeds(r, {Vec3(0.5, 0, 0)}), InputError);                      // on a face
  EXPECT_THROW(check_seeds(r, {Vec3(0.1, 0, 0), Vec3(0.1, 0, 1e-8)}), InputError);  // near-duplicate
  EXPECT_THROW(check_seeds(r, {Vec3(std::nan(""), 0, 0)}), InputError);
}

TEST(Quantiles, InvertTheRetainedFraction) {
  const model::Material m = scene::load_material("copper_ore");
  const double L = 5.47e-3, d_min = 0.25e-3;
  const SizeDistribution target = model::progeny_distribution(m, L, 20.0);
  const Quantiles q(target, L, d_min);
  EXPECT_EQ(q.x(0.0), 1.0);
  double last = 1.0;
  for (double p : {0.05, 0.2, 0.4, 0.6, 0.8}) {
    const double x = q.x(p);
    EXPECT_LE(x, last) << p;  // more mass retained above: a smaller size
    last = x;
    // x(p) is where the retained fraction 1 - passing/100 equals p (the table's resolution).
    EXPECT_NEAR(1.0 - target.passing(x * L) / 100.0, p, 2e-3) << p;
  }
}

}  // namespace
}  // namespace breaksim::fragmenter::detail
