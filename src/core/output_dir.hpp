#pragma once
/// \file Atomic outputs: a run writes into a temporary sibling folder, which replaces the
/// target folder only when every file is complete. A failed run leaves no half-written DIR.
#include <filesystem>
#include <string>

namespace breaksim {

/// A staging folder next to `target`; commit() renames it onto `target`. If destroyed without
/// commit(), the staging folder is removed.
class StagedDir {
public:
  /// Throws InputError if the parent of `target` cannot be created or written.
  explicit StagedDir(const std::filesystem::path& target);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  /// Path of a file inside the staging folder.
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  const std::filesystem::path& staging() const { return staging_; }
  /// Replaces `target` (removing an older one) by the staging folder.
  void commit();

private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

/// Writes `text` to `path` through a temporary file and a rename. Throws InputError on failure.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace breaksim
