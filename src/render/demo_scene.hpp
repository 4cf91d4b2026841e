#pragma once
/// \file Synthetic snapshots for the demo command, the tests and the benchmarks: Voronoi-like
/// convex fragments (a cube cut by random planes) scattered above a grey anvil. One definition,
/// so that "the demo scene" means the same thing in all three.
#include <cstdint>

#include "core/geometry.hpp"
#include "render/snapshot.hpp"

namespace breaksim::render {

/// Parameters of the synthetic scene.
struct DemoSceneOptions {
  int fragments = 60;  ///< number of bodies (>= 0, <= 1000000)
  int planes = 24;     ///< random cutting planes per fragment (>= 0); 24 gives ~20-30 faces
  int parents = 4;     ///< number of parent particles the fragments come from (>= 1)
  double size = 5e-3;  ///< typical fragment size (unit: m), > 0; sizes vary 0.35..1.4 x
  /// Half width of the region the fragments are scattered in (unit: m), >= 0;
  /// 0 (default) = 20 mm x max(1, (fragments / 60)^(1/3)), so that density stays about the same.
  double spread = 0.0;
  std::uint64_t seed = 1;  ///< the only source of randomness
  double time = 1.0e-4;    ///< snapshot time (unit: s)
};

/// Returns p cut by the half-space n . x <= d (n unit; p convex). If the plane passes within a
/// relative 1e-9 of a vertex, or misses p, p is returned unchanged.
ConvexPolyhedron clip_by_plane(const ConvexPolyhedron& p, const Vec3& n, double d);

/// A Voronoi-like convex cell of about `size` (unit: m), centred near the origin.
ConvexPolyhedron random_cell(double size, int planes, std::uint64_t seed);

/// The synthetic snapshot. Throws InputError on invalid options.
Snapshot make_demo_snapshot(const DemoSceneOptions& options);

}  // namespace breaksim::render
