#pragma once
#include <CLI/CLI.hpp>

namespace breaksim::cli {
/// Registers `breaksim study`: speed against error over a grid of settings.
void add_study_command(CLI::App& app, int& exit_code);
}  // namespace breaksim::cli
