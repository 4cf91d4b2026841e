#pragma once
/// \file Voronoi fragmenter: cuts a convex parent into convex fragments whose mass-size
/// distribution follows a target cumulative distribution. Owns Voro++ (never in this header).
/// Collision-hull simplification (a vertex cap) is done by the simulation (sim::simplify_hull),
/// which owns the hull algorithm; the fragments here are the exact cells.
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/random.hpp"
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
  /// Volume of a cell over its sieve size cubed, used to turn a planned fragment size into a
  /// planned volume (dimensionless, in (0.01, 10)). Measured on this project's cells: see README.
  double shape_factor = 0.4;
  /// Plan: a piece's length is that of a cell of the size at its middle and its size is taken at
  /// a uniform point of it, independently (exact in expectation where the size is realised);
  /// false: length and size at the same uniform point (dimensionless switch).
  bool uniform_in_piece = true;
  /// At most this many of the largest planned pieces are cut off as plane cuts, from the side
  /// away from the impact, each with its planned volume (exact) and its planned size (the cut's
  /// direction turns from the region's shortest axis to its longest) (dimensionless, [0, 100]).
  int cap_pieces = 6;
  /// Only pieces planned at least this size are plane cuts (unit: parent size L, >= 0).
  double cap_min_size = 0.4;
  /// Bisection steps on the cut's direction for the planned size (dimensionless, [0, 30]).
  int cap_angle_steps = 6;
  /// Fragments fitted in the first level: the largest `coarse_cells` planned fragments and one
  /// "rest" cell at the impact point are fitted first (few cells, cheap passes); the rest cell is
  /// then cut into the finer fragments and the fines cells. 0 = one level (dimensionless, >= 0).
  int coarse_cells = 8;
  /// Newton iterations of the first (coarse) level's weight fit (dimensionless, [0, 100]).
  int coarse_newton_iterations = 12;
  /// Rounds of size correction of the coarse level: each coarse cell gets the volume that gives
  /// its planned sieve size at its present shape, then the level is refitted (dimensionless, [0, 10]).
  int coarse_size_rounds = 0;
  /// Learn the shape factor per relative size for this parent shape (cached, see ShapeFactors):
  /// worth it when many parents share one shape (the particles of a drop test); otherwise the
  /// constant `shape_factor` is used (dimensionless switch).
  bool learn_shape = false;
  /// Parents cut per calibration round when a shape is learned (dimensionless, [1, 1000]).
  int calibration_seeds = 24;
  /// Calibration rounds when a shape is learned (dimensionless, [1, 10]).
  int calibration_rounds = 2;
  /// A largest planned fragment at least this size (unit: parent size L) is seeded as a slab across
  /// the parent's shortest principal axis, away from the impact (dimensionless; >= 1 = off).
  double slab_size = 0.9;
  /// Where that seed sits along the axis, as a fraction of the distance from the centroid to the
  /// surface (dimensionless, (0, 1)).
  double slab_depth = 0.6;
  /// Newton iterations of the last (fine) level's weight fit: 1 = one correction pass after the
  /// first tessellation (dimensionless, [0, 100]).
  int fine_newton_iterations = 1;
  /// A fine level holding more than this fraction of the parent's volume is fitted with
  /// `coarse_newton_iterations` instead (dimensionless, [0, 1]).
  double fine_fit_mass = 0.3;
  /// Relative tolerance on each cell's volume in the weight fit (dimensionless, (0, 1)); cells
  /// smaller than `volume_abs_tolerance` of the parent are judged on that absolute tolerance.
  double volume_tolerance = 1e-2;
  /// Absolute volume tolerance of the fit, as a fraction of the parent volume (dimensionless).
  double volume_abs_tolerance = 1e-5;
  /// A Newton step is shortened beforehand so that no face between two cells moves into a cell
  /// by more than this multiple of the cell's equivalent radius (the face shift is
  /// (dw_j - dw_i) / (2 d_ij)) (dimensionless, >= 0; 0 = off: steps are only halved after a pass
  /// shows them bad).
  double step_face_limit = 2.0;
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
  ConvexPolyhedron cell;         ///< the exact cell (unit: m)
  double volume = 0.0;           ///< exact cell volume (unit: m^3)
  double mass = 0.0;             ///< (unit: kg)
  Vec3 centroid = Vec3::Zero();  ///< (unit: m)
  Mat3 inertia = Mat3::Zero();   ///< about the centroid, from exact polyhedral integrals (unit: kg m^2)
  double sieve_size = 0.0;       ///< core::sieve_size of the cell (unit: m)
  double planned_size = 0.0;     ///< the size the plan gave this cell (unit: m)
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
  int cells = 0;          ///< cells in the final tessellation, fines cells included
  int empty_cells = 0;    ///< cells of the final tessellation that came out empty
  int tessellations = 0;  ///< Voro++ passes over any level (fit iterations included)
  int levels = 1;         ///< levels: plane cuts, coarse power cells, fine power cells
  int plane_cuts = 0;     ///< pieces cut off by planes
  /// Cells computed by Voro++ over every pass of every level, divided by the final cell count:
  /// the cost in plain tessellations of the same cells (dimensionless)
  double tessellation_equivalents = 0.0;
  double max_volume_error = 0.0;  ///< max |V - V_target| / V_target over fragment cells (dimensionless)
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

/// Volume / sieve size^3 of a planned cell as a function of its relative size s / L: a table over
/// log2(s / L) from 0 downward in steps of `step` (linear interpolation, constant beyond the ends).
struct ShapeFactors {
  double step = 0.25;     ///< bin width in log2(s / L) (dimensionless)
  std::vector<double> k;  ///< shape factor at log2(s / L) = -i step (dimensionless)
  /// The factor at unit size s (s / L).
  double at(double s) const;
};

/// The learned shape factors of a parent shape (the same key gives the same table, whatever the
/// order of calls and threads): cut `calibration_seeds` parents of the reference distribution,
/// compare each fragment's sieve size with its planned size per size bin, correct the table by
/// the mean log ratio, `calibration_rounds` times. Cached in memory by the parent's unit-size
/// vertices and faces, d_min / L and every setting that changes the cells; thread-safe.
std::shared_ptr<const ShapeFactors> learned_shape_factors(const ConvexPolyhedron& parent, const FragmenterSettings& settings);

/// One planned fragment, in the coordinates of the parent scaled to unit sieve size.
struct PlannedFragment {
  double volume = 0.0;  ///< (unit: L^3)
  double size = 0.0;    ///< planned sieve size (unit: L)
};

/// The plan of a fragmentation: the mass axis of `target` from the coarse end down to d_min is
/// cut into consecutive pieces; a piece starting at retained fraction q has its size s sampled at
/// a uniform fraction of its own extent, s = x(q + theta Delta), and the volume of a cell of
/// that size, Delta V0 = shape_factor s^3 (Delta solved by bisection). Sizes therefore follow the
/// target at every sieve, not only on a chosen series. `L` (m) the parent size, `V0` the
/// parent's volume at unit size, `d_min` (m); at most `max_fragments` pieces (the last takes
/// what is left). The pieces' volumes sum to V0 (1 - P(d_min)/100).
std::vector<PlannedFragment> plan_fragments(const SizeDistribution& target, double L, double V0, double d_min,
                                            const ShapeFactors& shape_factor, int max_fragments, Rng& rng,
                                            bool uniform_in_piece = true, double q_start = 0.0);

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
  std::vector<double> sieves;   ///< the sieves compared, descending (unit: m): by default the sqrt(2) series L..d_min plus d_min
  std::vector<double> target;   ///< target mass % passing each sieve
  std::vector<double> passing;  ///< fragments + fines, mass % of the parent passing
  std::vector<double> resolved_target;   ///< target conditioned on sizes above d_min, mass %
  std::vector<double> resolved_passing;  ///< fragments only, mass % of the fragments' mass
  double max_error = 0.0;                ///< max |passing - target| over the sieves (unit: points)
  double max_resolved_error = 0.0;       ///< max |resolved_passing - resolved_target| (unit: points)
  double t10_target = 0.0;               ///< target passing at L/10 (mass %)
  double t10 = 0.0;                      ///< fragments + fines passing at L/10 (mass %)
};

/// The fine evaluation grid: sizes L 2^(-k/8) from L down to d_min (m), plus the model's
/// anchors L/1.2, L/1.5, L/2, L/4, L/10 and d_min itself, descending, without duplicates.
std::vector<double> fine_sieves(double L, double d_min);

/// Sieve analysis on given sieves (m, descending); `max_error` is over those sieves.
PsdComparison compare_psd(const FragmentResult& result, const SizeDistribution& target, double d_min,
                          const std::vector<double>& sieves);

/// Sieve analysis of `result` against `target` (sizes by core::sieve_size, fines entries at
/// their recorded sizes). L = result.parent_size, `d_min` in m.
PsdComparison compare_psd(const FragmentResult& result, const SizeDistribution& target, double d_min);

}  // namespace breaksim::fragmenter
