#pragma once
/// \file Internal to the fragmenter (src/fragmenter only, and its tests): the plane cuts of
/// fragment(), the seam after the set-up: the largest planned pieces cut off the parent by
/// planes, each with its planned volume (exact, by the plane's offset) and its planned size (by
/// the plane's direction). Unit-size coordinates (parent sieve size 1), volumes in L^3.
#include <vector>

#include "core/random.hpp"
#include "fragmenter/fragmenter.hpp"
#include "fragmenter/internal/region.hpp"
#include "fragmenter/internal/setup.hpp"
#include "fragmenter/internal/tessellation.hpp"

namespace breaksim::fragmenter::detail {

/// The plane cuts of one fragmentation.
struct CapCuts {
  /// The pieces, in cut order: polyhedron CCW from outside, volume its exact polyhedral volume.
  std::vector<CellData> pieces;
  std::vector<PlannedFragment> plan;  ///< each piece's planned volume (its extent D times V0) and size
  std::vector<double> sizes;          ///< each piece's sieve size as cut, at most 1 (unit: L)
  Region rest;                        ///< what is left of the parent (the whole parent if no cut)
  Vec3 rest_inside = Vec3::Zero();    ///< the rest's centroid (0 = the parent's, if no cut)
  double q_taken = 0.0;               ///< retained mass fraction taken by the cuts, sum of the extents
};

/// Cuts at most st.cap_pieces pieces while the plan's next size x(q) is at least st.cap_min_size:
/// a piece's extent D on the mass axis is that of a cell of the size at its middle, shortened
/// until the most compact cut of volume D V0 is no coarser than the extent's smallest size; its
/// size is sampled uniformly inside the extent (one draw of `rng` per piece) and its direction
/// bisected (st.cap_angle_steps) for that size. The last piece of the axis is left to the
/// power cells. `s.impact`, `s.u` and `s.quantiles` as set up; `kf` the plan's shape factors.
CapCuts cut_caps(const FragmentSetup& s, const ShapeFactors& kf, const FragmenterSettings& st, Rng& rng);

}  // namespace breaksim::fragmenter::detail
