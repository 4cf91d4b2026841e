#pragma once
/// \file The validation study shared by `breaksim validate` and `breaksim study`: drops at a
/// series of nominal energies per material, compared with the Tavares model.
#include <functional>
#include <string>
#include <vector>

#include "scene/drop_scene.hpp"

namespace breaksim::cli {

/// Statistics of the drops at one nominal energy.
struct EnergyRow {
  double nominal_energy = 0;        ///< v^2/2 (unit: J/kg)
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
  bool psd_consistent = true;          ///< every size within max(2 points, 1.96 standard errors)
  std::vector<double> sieves, model_passing, passing;  ///< progeny distribution (m, %)
  double mass_error_relative = 0;
  double rebound_energy_ratio = 0;     ///< mean over unbroken particles (dimensionless)
  double wall_seconds = 0;
  std::uint64_t steps = 0;
};

struct MaterialResult {
  std::string material;
  std::vector<EnergyRow> rows;
};

/// The paper's 16 nominal energies: breakage probabilities from 0.1 % to 99.99 %, equally
/// spaced in the normal quantile of P0, mapped through the model's inverse (unit: J/kg).
std::vector<double> validation_energies(const model::Material& m, double size, int count = 16);

/// Runs the drops of `base` (its material, shape, size, settings, seed) at each energy.
/// `progress(material, energy index, drops done in this energy)` may be empty.
MaterialResult run_validation(const scene::DropScene& base, const std::vector<double>& energies, int particles,
                              int threads, const std::function<void(const std::string&, int, int, int)>& progress);

}  // namespace breaksim::cli
