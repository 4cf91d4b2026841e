#pragma once
/// \file Internal to the fragmenter (src/fragmenter only, and its tests): the first seam of
/// fragment(), the set-up of one fragmentation before any cut: the parent normalised to unit
/// sieve size, the impact point, and the plan's share of the target (the fines below d_min, the
/// retained fraction above it, the quantile table). No randomness is used here.
#include "fragmenter/fragmenter.hpp"
#include "fragmenter/internal/region.hpp"

namespace breaksim::fragmenter::detail {

/// The parent normalised to unit sieve size about its centroid: unit = (real - centre) / scale.
struct UnitParent {
  ConvexPolyhedron poly;       ///< unit coordinates
  Vec3 centre = Vec3::Zero();  ///< the parent's centroid (unit: m)
  double scale = 1.0;          ///< the parent's sieve size L (unit: m)
  double volume = 0.0;         ///< volume at unit size (unit: L^3)
  Region region;               ///< the whole parent as a region: its face planes and box
};

/// The parent at unit size; throws InputError if it is not a closed convex polyhedron or has no size.
UnitParent normalise(const ConvexPolyhedron& p);

/// Surface point of the parent along `dir` from the centroid (unit coordinates).
Vec3 surface_point(const UnitParent& u, const Vec3& dir);

/// Everything one fragmentation fixes before its first cut.
struct FragmentSetup {
  UnitParent u;
  /// Impact point in unit coordinates: the request's, or where the parent rests on its flattest
  /// side (the surface along minus its shortest principal axis).
  Vec3 impact = Vec3::Zero();
  double parent_volume = 0.0;  ///< exact polyhedral volume of the parent (unit: m^3)
  double parent_mass = 0.0;    ///< (unit: kg)
  double fines_percent = 0.0;  ///< the target's mass % passing d_min (Pf)
  /// Cells the lumped fines region is cut into: fines_cells, or 0 when Pf <= 0.001 % (the fines
  /// mass is then not realised as cells).
  int lumped_cells = 0;
  double lumped_cell_volume = 0.0;  ///< each lumped cell's volume, Pf/100 V0 / lumped_cells (unit: L^3)
  int max_fragments = 1;            ///< max(1, max_cells - lumped_cells)
  double q_end = 1.0;               ///< retained mass fraction above d_min, 1 - Pf/100
  Quantiles quantiles;              ///< the target's quantiles, unit sizes
};

/// The set-up of `rq` (settings already validated): throws InputError if d_min is not below the
/// parent's size, the target extends above it, or the impact point is not finite or outside.
FragmentSetup set_up(const FragmentRequest& rq, const FragmenterSettings& st);

}  // namespace breaksim::fragmenter::detail
