#include "core/output_dir.hpp"

#include <fstream>
#include <random>
#include <unistd.h>

#include "core/error.hpp"

namespace breaksim {
namespace fs = std::filesystem;

StagedDir::StagedDir(const fs::path& target) : target_(fs::absolute(target)) {
  std::error_code ec;
  const fs::path parent = target_.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError(target.string() + ": cannot create parent folder (" + ec.message() + ")");
  if (fs::exists(target_) && !fs::is_directory(target_)) {
    throw InputError(target.string() + ": exists and is not a folder");
  }
  staging_ = parent / ("." + target_.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw InputError(target.string() + ": cannot write here (" + ec.message() + ")");
  if (::access(staging_.c_str(), W_OK) != 0) throw InputError(target.string() + ": folder is not writable");
}

StagedDir::~StagedDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedDir::commit() {
  std::error_code ec;
  const fs::path old = target_.parent_path() / ("." + target_.filename().string() + ".old-" + std::to_string(::getpid()));
  if (fs::exists(target_)) {
    fs::rename(target_, old, ec);
    if (ec) throw InputError(target_.string() + ": cannot replace (" + ec.message() + ")");
  }
  fs::rename(staging_, target_, ec);
  if (ec) throw InputError(target_.string() + ": cannot move results into place (" + ec.message() + ")");
  committed_ = true;
  fs::remove_all(old, ec);
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path.string() + ": cannot write");
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(path.string() + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path.string() + ": cannot rename into place (" + ec.message() + ")");
}

}  // namespace breaksim
