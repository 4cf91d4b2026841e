#pragma once
#include <CLI/CLI.hpp>

namespace breaksim::cli {
/// Registers `breaksim drop`: a drop-test simulation (scene file or the built-in default).
void add_drop_command(CLI::App& app, int& exit_code);
}  // namespace breaksim::cli
