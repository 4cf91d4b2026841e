#pragma once
/// \file Writing a drop run's results (summary.json, events.csv, psd.csv).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/drop_scene.hpp"
#include "sim/drop.hpp"

namespace breaksim::cli {

/// Settings as JSON (every field, SI units in the key names where dimensional).
nlohmann::ordered_json settings_json(const sim::SimSettings& s);

/// Aggregated progeny distribution of the broken particles after the first impact.
struct ProgenyPsd {
  std::vector<double> sieves;          ///< sqrt(2) series from L down to d_min (unit: m)
  std::vector<double> model_passing;   ///< mass-weighted model distribution at each t10 (mass %)
  std::vector<double> passing;         ///< fragments + fines (mass %)
  std::vector<double> resolved;        ///< fragments only (mass %)
  double max_error_points = 0.0;       ///< max |passing - model| (points)
  double t10 = 0.0;                    ///< mass % of the progeny passing L/10, fragments + fines
  double t10_resolved = 0.0;           ///< the same for the fragments only
  int broken = 0;
};
ProgenyPsd progeny_psd(const scene::DropScene& scene, const sim::DropResult& r);

/// Writes summary.json, events.csv and psd.csv into `dir`.
void write_drop_outputs(const std::filesystem::path& dir, const scene::DropScene& scene, const sim::DropResult& r);

}  // namespace breaksim::cli
