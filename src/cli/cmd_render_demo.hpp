#pragma once
#include <CLI/CLI.hpp>

namespace breaksim::cli {
/// Registers `breaksim render-demo`: renders one frame of a synthetic fragment scene to PNG.
void add_render_demo_command(CLI::App& app, int& exit_code);
}  // namespace breaksim::cli
