#pragma once
#include <CLI/CLI.hpp>

namespace breaksim::cli {
/// Registers `breaksim validate`: the reference paper's drop test (2 materials x 16 energies),
/// simulated and compared with the model, with plots; `--repeated` for impacts to failure.
void add_validate_command(CLI::App& app, int& exit_code);
}  // namespace breaksim::cli
