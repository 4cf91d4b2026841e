#pragma once
/// \file Writing a drop run's results (summary.json, events.csv, psd.csv).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/drop_scene.hpp"
#include "sim/drop.hpp"
#include "study/progeny.hpp"

namespace breaksim::cli {

/// Settings as JSON (every field of sim::setting_fields(), SI units in the key names where dimensional).
nlohmann::ordered_json settings_json(const sim::SimSettings& s);

/// The fragmenter's settings as JSON (every field of fragmenter::fragmenter_fields(), SI units in
/// the key names where dimensional): the "fragmenter" object of the drop, validate and fragment
/// commands' summary.json.
nlohmann::ordered_json fragmenter_json(const fragmenter::FragmenterSettings& s);

/// Writes summary.json, events.csv and psd.csv into `dir`.
void write_drop_outputs(const std::filesystem::path& dir, const scene::DropScene& scene, const sim::DropResult& r);

}  // namespace breaksim::cli
