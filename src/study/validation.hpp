#pragma once
/// \file The validation experiment shared by `breaksim validate` and `breaksim study`: drops at a
/// series of nominal energies per material, compared with the Tavares model (breakage fraction
/// with its Clopper-Pearson interval, t10, progeny distribution, rebound).
#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "scene/drop_scene.hpp"

namespace breaksim::study {

/// Statistics of the drops at one nominal energy.
struct EnergyRow {
  double nominal_energy = 0;  ///< v^2/2 (unit: J/kg)
  int particles = 0, broken = 0;
  double absorbed_mean = 0, absorbed_sd = 0;  ///< specific energy of the first impact (unit: J/kg)
  double fraction_broken = 0;
  double ci95_low = 0, ci95_high = 0;  ///< Clopper-Pearson interval of the fraction
  double model_P0_nominal = 0;         ///< P0 at the nominal energy
  double model_P0_absorbed = 0;        ///< mean of P0 over the absorbed energies
  bool model_inside_ci = false;        ///< model_P0_absorbed inside [ci95_low, ci95_high]
  double t10 = 0, t10_resolved = 0;    ///< progeny (fragments + fines / fragments only) (mass %)
  double model_t10 = 0;                ///< mass-weighted model t10 at the breaking energies (mass %)
  double max_psd_error_points = 0;
  bool psd_consistent = true;                          ///< every size within max(2 points, 1.96 standard errors)
  std::vector<double> sieves, model_passing, passing;  ///< progeny distribution (m, %)
  double mass_error_relative = 0;
  double rebound_energy_ratio = 0;  ///< mean over unbroken particles (dimensionless)
  double wall_seconds = 0;
  std::uint64_t steps = 0;
};

/// One scalar column of an EnergyRow as written out (summary.json and the per-material CSV):
/// the one definition of the row's names, order and units.
struct EnergyColumn {
  const char* json_key;  ///< key in summary.json (SI unit in the name where dimensional)
  const char* csv_key;   ///< header in the CSV
  std::variant<double, int, bool, std::uint64_t> (*value)(const EnergyRow&);
};

/// Every scalar column of an EnergyRow, in output order (the progeny distribution vectors are
/// written separately).
const std::vector<EnergyColumn>& energy_columns();

struct MaterialResult {
  std::string material;
  std::vector<EnergyRow> rows;
};

/// Clopper-Pearson exact two-sided 95 % interval of a binomial fraction: `broken` of `n`.
struct FractionInterval {
  double low = 0, high = 1;
};
FractionInterval clopper_pearson_95(int n, int broken);

/// The statistics of one drop test `r` of scene `sc` with `particles` drops (its first impacts).
EnergyRow energy_row(const scene::DropScene& sc, const sim::DropResult& r, int particles);

/// The paper's 16 nominal energies: breakage probabilities from 0.1 % to 99.99 %, equally
/// spaced in the normal quantile of P0, mapped through the model's inverse (unit: J/kg).
std::vector<double> validation_energies(const model::Material& m, double size, int count = 16);

/// Runs the drops of `base` (its material, shape, size, settings, seed) at each energy.
/// `progress(drops done, drops total)` may be empty.
MaterialResult run_validation(const scene::DropScene& base, const std::vector<double>& energies, int particles, int threads,
                              const std::function<void(int, int)>& progress);

/// The same for several materials (one base scene and energy list each) as one queue of drops:
/// no barrier between energies or materials. `wall_seconds` of a row is the sum of its lanes'
/// wall times (unit: s).
std::vector<MaterialResult> run_validations(const std::vector<scene::DropScene>& bases,
                                            const std::vector<std::vector<double>>& energies, int particles, int threads,
                                            const std::function<void(int, int)>& progress);

/// What one validation runs: a base scene per material (the given base with that material) and
/// its nominal energies, checked.
struct ValidationPlan {
  std::vector<scene::DropScene> bases;
  std::vector<model::Material> materials;
  std::vector<std::vector<double>> energies;  ///< per material (unit: J/kg)
  int particles = 48;                         ///< drops per energy
  int total_drops = 0;
};
/// Loads `materials` (presets or paths; their names must differ), takes `energies` (J/kg, each
/// in (0, Emax) of every material; empty: the paper's `energy_count` energies per material) and
/// checks `particles` >= 1. When the bodies are followed to rest (`follow`), every energy's run
/// is bounded like a drop of all the particles (`allow_long_run` lifts it). Throws InputError
/// with the command line's messages (`--materials`, `--energies`, ...).
ValidationPlan plan_validation(const scene::DropScene& base, const std::vector<std::string>& materials,
                               const std::vector<double>& energies, int energy_count, int particles, bool follow,
                               bool allow_long_run);
/// Runs a plan (`progress(drops done, total)` may be empty).
std::vector<MaterialResult> run_plan(const ValidationPlan& plan, int threads, const std::function<void(int, int)>& progress);

/// The progeny of every broken particle of a material, pooled over the energies (every particle
/// has the same mass), against the model's distribution at their own t10.
struct PooledPsdGap {
  double gap_points = 0;  ///< largest |pooled passing - pooled model| over the sizes (points)
  int broken = 0;         ///< broken particles pooled
};
PooledPsdGap pooled_psd_gap(const MaterialResult& result);

}  // namespace breaksim::study
