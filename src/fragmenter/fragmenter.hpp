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
  /// Relative tolerance on each cell's volume in the weight fit (dimensionless); cells smaller
  /// than `volume_abs_tolerance` of the parent are judged on that absolute tolerance instead.
  double volume_tolerance = 5e-2;
  /// Absolute volume tolerance of the fit, as a fraction of the parent volume (dimensionless).
  double volume_abs_tolerance = 1e-5;
  /// Newton iterations per weight fit (dimensionless, >= 0).
  int max_newton_iterations = 12;
  /// A Newton step is shortened beforehand so that no face between two cells moves into a cell
  /// by more than this multiple of the cell's equivalent radius (the face shift is
  /// (dw_j - dw_i) / (2 d_ij)) (dimensionless, >= 0; 0 = off: steps are only halved after a pass
  /// shows them bad).
  double step_face_limit = 2.0;
  /// Layouts tried (dimensionless, >= 1): the first with an assumed volume / size^3 of a cell,
  /// the others with the one measured per size class on the first; the best sieve match is kept.
  int shape_passes = 4;
  /// Rounds of size-class correction per layout: target volumes are moved so that cells land
  /// inside their size classes, then the weights are refitted (dimensionless, >= 0).
  int correction_rounds = 3;
  /// The search stops as soon as the objective, max over the sieves of |passing - target| with
  /// the error at L/10 (t10) counted 4 times, is at most this (unit: mass % points); 0 = always
  /// run every layout and round.
  double target_error = 1.5;
  /// Initial weights are lowered until every seed lies inside its own power cell with this
  /// margin: w_j - w_i <= own_cell_margin * |s_i - s_j|^2 for every pair, so that no cell of the
  /// first pass is empty (dimensionless, in [0, 1); 0 = off: an emptying guess is shrunk instead).
  double own_cell_margin = 0.8;
  /// Number of cells the lumped fines region near the impact point is cut into (dimensionless, >= 1).
  int fines_cells = 4;
  /// Equal-mass entries the lumped fines mass is recorded as, at the target's quantiles below
  /// d_min (dimensionless, >= 1).
  int fines_classes = 8;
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
///
/// Two kinds of entries: (1) cells cut as fragments that came out below d_min: their real sieve
/// size and exact mass; (2) the lumped fines region (cells near the impact point cut only to
/// carry the target's mass below d_min): its mass is split into `fines_classes` equal-mass
/// entries whose sizes are *nominal*, the target's quantiles below d_min, not cell sizes.
/// `volume` = parent volume - sum of fragment volumes, so it also carries Voro++'s round-off.
struct Fines {
  std::vector<double> sizes;   ///< sieve size of each entry: real (kind 1) or nominal (kind 2) (unit: m)
  std::vector<double> masses;  ///< mass of each entry (unit: kg)
  double volume = 0.0;         ///< total volume: parent volume - sum of fragment volumes (unit: m^3)
  double mass = 0.0;           ///< total mass, density * volume (unit: kg)
  double lumped_mass = 0.0;    ///< mass of the lumped region, kind 2 (unit: kg)
  int lumped_cells = 0;        ///< cells the lumped region was cut into (dimensionless)
};

/// Diagnostics of one fragmentation.
struct FragmentStats {
  int cells = 0;                   ///< cells in the final tessellation, fines cells included
  int empty_cells = 0;             ///< cells of the final tessellation that came out empty
  int tessellations = 0;           ///< Voro++ tessellations computed (fit iterations included)
  double max_volume_error = 0.0;   ///< max |V - V_target| / V_target over fragment cells (dimensionless)
};

/// Result of one fragmentation (SI units, parent frame).
struct FragmentResult {
  std::vector<Fragment> fragments;
  Fines fines;
  double parent_volume = 0.0;  ///< exact polyhedral volume of the parent (unit: m^3)
  double parent_mass = 0.0;    ///< (unit: kg)
  double parent_size = 0.0;    ///< core::sieve_size of the parent (unit: m)
  std::vector<Vec3> seeds;     ///< seed of every cell of the final tessellation, parent frame (unit: m)
  FragmentStats stats;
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

/// Plain (unweighted) Voronoi cells of `seeds` (unit: m) clipped to the convex `parent` by its
/// face planes, in seed order; an empty cell is returned with no vertices. Same normalisation
/// and validation as fragment() (seeds strictly inside, no two closer than 1e-6 of the size).
/// Used as the cost reference of the benchmark and by tests. Throws InputError on bad input.
std::vector<ConvexPolyhedron> voronoi_cells(const ConvexPolyhedron& parent, const std::vector<Vec3>& seeds);

/// Comparison of a fragmentation's mass-size distribution with its target.
struct PsdComparison {
  std::vector<double> sieves;            ///< sqrt(2) series from L down to d_min, plus d_min (unit: m), descending
  std::vector<double> target;            ///< target mass % passing each sieve
  std::vector<double> passing;           ///< fragments + fines, mass % of the parent passing
  std::vector<double> resolved_target;   ///< target conditioned on sizes above d_min, mass %
  std::vector<double> resolved_passing;  ///< fragments only, mass % of the fragments' mass
  double max_error = 0.0;                ///< max |passing - target| over the sieves (unit: points)
  double max_resolved_error = 0.0;       ///< max |resolved_passing - resolved_target| (unit: points)
  double t10_target = 0.0;               ///< target passing at L/10 (mass %)
  double t10 = 0.0;                      ///< fragments + fines passing at L/10 (mass %)
};

/// Sieve analysis of `result` against `target` (sizes by core::sieve_size, fines entries at
/// their recorded sizes). L = result.parent_size, `d_min` in m.
PsdComparison compare_psd(const FragmentResult& result, const SizeDistribution& target, double d_min);

}  // namespace breaksim::fragmenter
