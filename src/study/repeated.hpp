#pragma once
/// \file Repeated impacts (`breaksim validate --repeated`): one particle relaunched face-down at a
/// fixed fraction of E50 until it breaks, against the impact count that the damage law (eqs. 4-5)
/// predicts for the same fracture energy.
#include <cstdint>
#include <string>
#include <vector>

#include "model/material.hpp"
#include "sim/drop.hpp"

namespace breaksim::study {

/// One particle of a repeated-impact experiment.
struct RepeatedParticle {
  int index = 0;               ///< particle number 0..n-1 (its lane seed derives from it)
  double fracture_energy = 0;  ///< its sampled E_0 (unit: J/kg)
  double absorbed = 0;         ///< specific energy of its last simulated impact (unit: J/kg)
  bool broke = false;          ///< broke within max_impacts
  int impacts_simulated = -1;  ///< impacts until it broke; -1 if it did not
  /// Impacts the damage law predicts with the absorbed energy per impact / with the nominal
  /// energy; -1 if more than max_impacts.
  int impacts_model = -1, impacts_model_nominal = -1;
};

/// One material at one fraction of E50.
struct RepeatedCase {
  std::string material;
  double fraction_of_e50 = 0;  ///< (dimensionless)
  double impact_energy = 0;    ///< fraction x E50 = v^2/2 of each impact (unit: J/kg)
  int particles = 0;
  int broken = 0;               ///< broken within max_impacts
  int same_count_as_model = 0;  ///< broke at the predicted count, or both unbroken
  /// Histograms over the impact count 0..max_impacts; the last bin (max_impacts + 1) counts
  /// particles that did not break (simulated) or would not (model).
  std::vector<int> histogram_simulated, histogram_model, histogram_model_nominal;
  std::vector<RepeatedParticle> rows;
};

/// Runs `particles` particles of `material` with the shape, size and settings of `base` (its
/// gravity is set to 0: each impact is relaunched), impacts of `fraction` x E50, at most
/// `max_impacts` each. Particle i's lane seed is seed * 7919 + i.
RepeatedCase run_repeated_impacts(const model::Material& material, const sim::DropSpec& base, double fraction, int particles,
                                  std::uint64_t seed, int max_impacts);

}  // namespace breaksim::study
