#pragma once
/// \file Helpers shared by the CLI's subcommands: exit codes and option checks.
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

namespace breaksim::cli {

/// Exit code of a successful run.
inline constexpr int kExitOk = 0;
/// Exit code of an internal error (a bug: please report it).
inline constexpr int kExitInternal = 1;
/// Exit code for bad input (options, files, parameters, settings).
inline constexpr int kExitBadInput = 2;
/// Exit code for a failure of the environment (plot driver or ffmpeg missing or failing, a
/// write or rename that fails, out of memory).
inline constexpr int kExitEnvironment = 3;

/// Largest seed accepted on the command line and in scenes (2^63 - 1: never wraps).
inline constexpr long long kMaxSeed = 9223372036854775807LL;

/// Adds `--force` (replace an existing output folder that breaksim did not write).
inline CLI::Option* add_force_flag(CLI::App* c, bool& force) {
  return c->add_flag("--force", force,
                     "Replace an existing output even if it is not an earlier breaksim output of this kind");
}

}  // namespace breaksim::cli
