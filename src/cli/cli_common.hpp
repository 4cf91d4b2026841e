#pragma once
/// \file Helpers shared by the CLI's subcommands.
#include <string>

#include <CLI/CLI.hpp>

namespace breaksim::cli {

/// Exit code for bad input (options, files, parameters).
inline constexpr int kExitBadInput = 2;

}  // namespace breaksim::cli
