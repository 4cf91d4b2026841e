#pragma once
#include <CLI/CLI.hpp>

namespace breaksim::cli {
/// Registers `breaksim fragment`: cuts one parent into fragments that follow the model's
/// progeny distribution, and writes fragments.csv, psd.csv, fragments.obj and summary.json.
void add_fragment_command(CLI::App& app, int& exit_code);
/// Registers `breaksim fragment-study`: accuracy of the fragmenter over energies, materials and
/// seeds against the model's progeny distribution (CSV on stdout).
void add_fragment_study_command(CLI::App& app, int& exit_code);
}  // namespace breaksim::cli
