#pragma once
/// \file Voronoi fragmenter: cuts a convex parent into convex fragments whose mass-size
/// distribution follows a target cumulative distribution. Owns Voro++ (never in this header).
/// Collision-hull simplification (a vertex cap) is done by the simulation (sim::simplify_hull),
/// which owns the hull algorithm; the fragments here are the exact cells.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/size_distribution.hpp"

namespace breaksim::fragmenter {

/// Settings of the fragmenter; every field has its unit and default.
struct FragmenterSettings {
  /// Minimum fragment size kept as a body; smaller cells go to the fines record (unit: m).
  double d_min = 0.25e-3;
  /// Refinement of fragment sizes toward the impact point: 0 = none (dimensionless, >= 0).
  double impact_refinement = 1.0;
  /// Maximum number of cells one parent is cut into (bounds the cost) (dimensionless).
  int max_cells = 4000;
};

/// One convex fragment, in the parent's frame (SI units).
struct Fragment {
  ConvexPolyhedron cell;          ///< the exact cell (unit: m)
  double volume = 0.0;            ///< exact cell volume (unit: m^3)
  double mass = 0.0;              ///< (unit: kg)
  Vec3 centroid = Vec3::Zero();   ///< (unit: m)
  Mat3 inertia = Mat3::Zero();    ///< about the centroid, from exact polyhedral integrals (unit: kg m^2)
  double sieve_size = 0.0;        ///< core::sieve_size of the cell (unit: m)
};

/// Mass that left as fines (cells below d_min): kept, never lost.
struct Fines {
  std::vector<double> sizes;   ///< sieve size of each fine cell (unit: m)
  std::vector<double> masses;  ///< mass of each fine cell (unit: kg)
  double volume = 0.0;         ///< total volume (unit: m^3)
  double mass = 0.0;           ///< total mass (unit: kg)
};

struct FragmentResult {
  std::vector<Fragment> fragments;
  Fines fines;
  double parent_volume = 0.0;  ///< (unit: m^3)
  double parent_mass = 0.0;    ///< (unit: kg)
};

/// Input of one fragmentation.
struct FragmentRequest {
  ConvexPolyhedron parent;           ///< convex parent in its own frame (unit: m)
  double density = 0.0;              ///< (unit: kg/m^3), > 0
  SizeDistribution target;           ///< target cumulative mass distribution of the progeny
  std::optional<Vec3> impact_point;  ///< contact point in the parent's frame (unit: m), if any
  std::uint64_t seed = 0;            ///< the only source of randomness
};

/// Cuts the parent. Throws InputError on invalid input (non-convex or degenerate parent,
/// d_min >= parent size, bad density) before Voro++ is reached. Deterministic for a seed.
/// Guarantees: sum of fragment volumes + fines volume = parent volume to 1e-12 relative.
FragmentResult fragment(const FragmentRequest& request, const FragmenterSettings& settings);

}  // namespace breaksim::fragmenter
