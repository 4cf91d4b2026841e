#pragma once
#include <CLI/CLI.hpp>

namespace breaksim::cli {
/// Registers `breaksim model`: the Tavares model's predictions for one material and size.
void add_model_command(CLI::App& app, int& exit_code);
}  // namespace breaksim::cli
