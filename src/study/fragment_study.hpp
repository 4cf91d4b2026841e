#pragma once
/// \file `breaksim fragment-study`: accuracy of the fragmenter alone against the model's progeny
/// distribution, over seeds, per target (material and t10).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "fragmenter/fragmenter.hpp"
#include "model/material.hpp"

namespace breaksim::study {

/// One target: a material and a t10, from a breakage probability (P, E given) or fixed (P, E NaN).
struct FragmentCase {
  model::Material material;
  double probability = 0;  ///< P0 giving the energy; NaN for a fixed-t10 target
  double energy = 0;       ///< specific impact energy (unit: J/kg); NaN for a fixed-t10 target
  double t10 = 0;          ///< target t10 (mass %)
};

/// What every case shares.
struct FragmentStudySetup {
  ConvexPolyhedron parent;  ///< scaled to sieve size `size` (unit: m)
  double size = 0;          ///< parent sieve size L (unit: m)
  fragmenter::FragmenterSettings settings;
  int seeds = 20;              ///< seeds 1..seeds per case
  bool random_impact = false;  ///< impact at a random surface point per seed (as in a drop)
};

/// One fragment of one seed.
struct FragmentCell {
  int seed = 0;
  double volume_fraction = 0;      ///< volume / parent volume
  double size_over_L = 0;          ///< sieve size / L
  double planned_size_over_L = 0;  ///< planned size / L
};

/// Results of one case over the seeds.
struct FragmentCaseResult {
  std::vector<double> sieves;        ///< fine grid (unit: m)
  std::vector<double> target;        ///< model passing at each sieve (mass %)
  std::vector<double> mean;          ///< mean over the seeds of the passing, fragments + fines (mass %)
  std::vector<double> spread_sd;     ///< seed-to-seed standard deviation (points); 0 with one seed
  double max_mean_error = 0;         ///< max |mean - target| (points)
  double at_size_over_L = 0;         ///< where it is
  double mean_t10_error = 0;         ///< |mean t10 - target t10| (points)
  double max_spread_sd = 0;          ///< (points)
  double mean_single_max_error = 0;  ///< mean over the seeds of each seed's max error (points)
  double mean_fragments = 0, mean_fines_percent = 0, mean_tessellations = 0, mean_tessellation_equivalents = 0;
  double mean_cpu_ms = 0, median_cpu_ms = 0;  ///< CPU time of one parent (unit: ms)
  std::vector<FragmentCell> cells;
  /// mean - target at the sieve L / ratio, if the grid has it (points).
  std::optional<double> anchor_error(double L, double ratio) const;
};

/// Fragments the parent with seeds 1..setup.seeds toward `c`'s target.
FragmentCaseResult run_fragment_case(const FragmentStudySetup& setup, const FragmentCase& c);

/// A point on the surface of `p` in a direction drawn uniformly from `seed`: where a particle of
/// random orientation touches the anvil first is, to first order, anywhere on its surface (unit: m).
Vec3 random_surface_point(const ConvexPolyhedron& p, std::uint64_t seed);

}  // namespace breaksim::study
