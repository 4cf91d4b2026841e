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
#include "fragmenter/settings.hpp"  // FragmenterSettings and its field table

namespace breaksim::fragmenter {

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
