#pragma once
/// \file Loading materials (TOML) by preset name or path.
#include <string>
#include <vector>

#include "model/material.hpp"

namespace breaksim::scene {

/// Directory of shipped data (materials, meshes, scenes): $BREAKSIM_ASSETS if set, else the
/// source tree's assets/ folder recorded at build time.
std::string assets_dir();

/// Names of the shipped material presets (files under assets/materials/).
std::vector<std::string> material_presets();

/// Loads a material from a preset name ("copper_ore") or a path to a .toml file. Every key of
/// model::Material is required; unknown keys, wrong units and out-of-range values raise
/// InputError naming the key.
model::Material load_material(const std::string& name_or_path);

/// Parses a material from TOML text; `where` names the source in messages.
/// The checks of a material file on a material built otherwise (e.g. from Python keyword
/// arguments): model::validate and the plausible ranges; throws InputError "<where>: <key>: ...".
void check_material(const model::Material& m, const std::string& where);
model::Material parse_material(const std::string& toml_text, const std::string& where);

}  // namespace breaksim::scene
