#pragma once
/// \file Helpers shared by the CLI's subcommands: exit codes and option checks.
#include <charconv>
#include <cstdint>
#include <system_error>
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

/// Validator for an integer option in [lo, hi]: rejects text that is not a whole decimal
/// integer and values that would overflow or wrap (CLI11's own conversion may saturate).
inline CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        long long v = 0;
        const char* b = text.data();
        const char* e = b + text.size();
        const auto [ptr, ec] = std::from_chars(b, e, v);
        if (ec == std::errc::result_out_of_range || (ec == std::errc() && ptr == e && (v < lo || v > hi))) {
          return "'" + text + "' is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        }
        if (ec != std::errc() || ptr != e || text.empty()) return "'" + text + "' is not an integer";
        return {};
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

/// Adds `--force` (replace an existing output folder that breaksim did not write).
inline CLI::Option* add_force_flag(CLI::App* c, bool& force) {
  return c->add_flag("--force", force, "Replace an existing output even if it is not an earlier breaksim output of this kind");
}

}  // namespace breaksim::cli
