#pragma once
/// \file Convex hulls of point sets (Bullet's btConvexHullComputer behind a core-type interface).
#include <vector>

#include "core/geometry.hpp"

namespace breaksim::sim {

/// Convex hull of `points` (unit: m) as a closed polyhedron with planar, outward-oriented
/// faces. Throws InputError if the points are fewer than 4, not finite, or coplanar.
ConvexPolyhedron convex_hull(const std::vector<Vec3>& points);

/// A hull of at most `max_vertices` (>= 4) vertices chosen among p's vertices by farthest-point
/// sampling (deterministic), so it lies inside p. Returns p itself if it is small enough.
ConvexPolyhedron simplify_hull(const ConvexPolyhedron& p, int max_vertices);

}  // namespace breaksim::sim
