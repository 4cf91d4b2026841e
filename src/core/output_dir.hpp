#pragma once
/// \file Safe, atomic outputs.
///
/// Rules (README, "Outputs and exit codes"):
/// - A run writes into a hidden staging folder `.NAME.tmp-PID` beside its target and renames it
///   onto the target only when every file is complete: a failed run leaves nothing half-written.
/// - Every output folder carries a marker file (`.breaksim-output`, naming the kind of output).
///   An existing target is replaced only if it is an earlier breaksim output of the same kind or
///   an empty folder; anything else is refused (InputError) unless `force` is set.
/// - Paths are normalised (trailing slash, `.`, `..`); the current folder (or one containing
///   it) and `/` are never a target; two outputs of one run may neither coincide nor nest.
/// - Staging folders are removed on SIGINT/SIGTERM/SIGHUP (install_signal_cleanup) and stale
///   ones left by a killed process (dead PID) are removed by the next run writing beside them.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace breaksim {

/// Name of the marker file written into every output folder.
inline constexpr const char* kOutputMarker = ".breaksim-output";

/// Absolute, lexically normal form of `p` without a trailing separator. Throws InputError
/// (naming `what`, e.g. "--out") for an empty path, `/`, or the current folder or one that
/// contains it.
std::filesystem::path normalise_output_path(const std::filesystem::path& p, const std::string& what);

/// Throws InputError if two of the (option name, path) outputs are the same location or one lies
/// inside another (compared after normalisation and with symbolic links resolved).
void check_distinct_outputs(const std::vector<std::pair<std::string, std::filesystem::path>>& outputs);

/// True if `dir` is a folder with a marker of this `kind`, or an empty folder.
bool is_replaceable_output(const std::filesystem::path& dir, const std::string& kind);

/// A file name derived from an input (e.g. a material's name) made safe to use inside an
/// output folder: characters other than [A-Za-z0-9._+-] become '_', a leading '.' becomes '_',
/// at most 100 characters. Never contains a separator, never "." or "..".
std::string safe_file_name(const std::string& name);

/// A staging folder next to `target`; commit() renames it onto `target`. If destroyed without
/// commit() (or on SIGINT/SIGTERM when install_signal_cleanup() was called), the staging folder
/// is removed.
class StagedDir {
public:
  /// `kind` names the output ("drop", "validate", ...); `what` the option for messages.
  /// Throws InputError if `target` exists and is not a folder, or is a folder that is not an
  /// earlier breaksim output of this kind (unless `force`), or if its parent cannot be created
  /// or written. Removes stale staging folders of dead processes beside `target`.
  StagedDir(const std::filesystem::path& target, const std::string& kind, bool force = false, const std::string& what = "--out");
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  /// Path of a file inside the staging folder; `name` must be a plain file name.
  std::filesystem::path file(const std::string& name) const;
  const std::filesystem::path& staging() const { return staging_; }
  /// The normalised target folder.
  const std::filesystem::path& target() const { return target_; }
  /// Replaces `target` (an older output of the same kind) by the staging folder. Throws
  /// EnvironmentError if a rename fails; the staging folder is then kept for inspection only
  /// until this object is destroyed.
  void commit();

private:
  void remove_created();
  std::filesystem::path target_, staging_;
  std::string kind_, what_;
  std::vector<std::filesystem::path> created_;  // parent folders this object created (outermost first)
  bool committed_ = false;
};

/// Checks a single output file (e.g. `--video`) before any work, creating nothing: the nearest
/// existing ancestor is a writable folder, the path is not a folder, and not an existing file
/// unless `force`. Returns its normalised path.
std::filesystem::path check_output_file(const std::filesystem::path& path, bool force, const std::string& what);

/// Writes `text` to `path` through a temporary file and a rename. Throws EnvironmentError on
/// failure (a full disk, a vanished folder) and leaves no temporary file.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

/// Blocks SIGINT, SIGTERM and SIGHUP in the calling thread (call it first in main(), before any
/// thread starts, so that every thread inherits the mask) and starts a thread that, on one of
/// them, removes every live staging folder and ends the process by that signal.
void install_signal_cleanup();

/// Reads at most `max_bytes` of a regular file. Throws InputError naming `path` for a missing
/// file, a folder, a device or FIFO, an unreadable file or one larger than the bound.
std::string read_file_bounded(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace breaksim
