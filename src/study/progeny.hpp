#pragma once
/// \file The progeny size distribution of a drop test against the model's (mass-weighted over the
/// broken particles).
#include <vector>

#include "scene/drop_scene.hpp"
#include "sim/drop.hpp"

namespace breaksim::study {

/// Aggregated progeny distribution of the broken particles after the first impact.
struct ProgenyPsd {
  std::vector<double> sieves;         ///< fine grid: L 2^(-k/8) to d_min, with L/1.2, L/1.5, L/10 (unit: m)
  std::vector<double> model_passing;  ///< mass-weighted model distribution at each t10 (mass %)
  std::vector<double> passing;        ///< fragments + fines (mass %)
  std::vector<double> resolved;       ///< fragments only (mass %)
  double max_error_points = 0.0;      ///< max |passing - model| (points)
  /// Standard error of `passing` as the mass-weighted mean over the broken particles (points);
  /// 0 with fewer than two broken particles.
  std::vector<double> standard_error;
  /// Every size within max(2 points, 1.96 standard errors) of the model: the progeny of this many
  /// parents is consistent with the model (a single parent with two big fragments cannot follow a
  /// continuous curve; see the fragmenter's section of the README).
  bool consistent = true;
  double t10 = 0.0;           ///< mass % of the progeny passing L/10, fragments + fines
  double t10_resolved = 0.0;  ///< the same for the fragments only
  int broken = 0;
};
/// The progeny of the broken particles of drop test `r` (scene `scene`) after their first
/// impact, against the mass-weighted model distribution at each particle's t10.
ProgenyPsd progeny_psd(const scene::DropScene& scene, const sim::DropResult& r);

}  // namespace breaksim::study
