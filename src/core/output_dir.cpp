#include "core/output_dir.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <algorithm>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.hpp"

namespace breaksim {
namespace fs = std::filesystem;

namespace {

// Live staging folders, removed by the signal thread.
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& registry() {
  static std::set<std::string> r;
  return r;
}
void register_staging(const fs::path& p) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry().insert(p.string());
}
void unregister_staging(const fs::path& p) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry().erase(p.string());
}

std::string marker_text(const std::string& kind, const std::vector<std::string>& files = {}) {
  std::string t = "breaksim output\nkind = " + kind + "\nfiles:\n";
  for (const std::string& f : files) t += f + "\n";
  return t;
}

struct Marker {
  std::string kind;             // "" if there is no valid marker
  std::set<std::string> files;  // the files breaksim wrote there
};

Marker read_marker(const fs::path& dir) {
  Marker m;
  std::ifstream in(dir / kOutputMarker);
  if (!in) return m;
  std::string first, second, third;
  std::getline(in, first);
  std::getline(in, second);
  std::getline(in, third);
  if (first != "breaksim output" || second.rfind("kind = ", 0) != 0 || third != "files:") return m;
  m.kind = second.substr(7);
  for (std::string f; std::getline(in, f);)
    if (!f.empty()) m.files.insert(f);
  return m;
}

std::string marker_kind(const fs::path& dir) { return read_marker(dir).kind; }

// The first entry of `dir` that an earlier output of `kind` did not write, or "" if none.
std::string foreign_entry(const fs::path& dir, const Marker& m) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n == kOutputMarker) continue;
    std::error_code ec2;
    if (!m.files.count(n) || !fs::is_regular_file(fs::symlink_status(e.path(), ec2))) return n;
  }
  return ec ? std::string("(unreadable folder)") : std::string();
}

// True if `inner` is `outer` or lies inside it (both absolute and normal).
bool within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin(), o = outer.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

fs::path resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(p, ec);
  if (ec) r = p;
  if (!r.has_filename() && r.has_parent_path() && r != r.root_path()) r = r.parent_path();
  return r;
}

// Removes `.NAME.tmp-PID` and `.NAME.old-PID` folders beside `target` left by dead processes
// (only breaksim outputs: folders with a marker).
void remove_stale_staging(const fs::path& target) {
  const std::string prefix = "." + target.filename().string() + ".";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) != 0) continue;
    const std::string rest = n.substr(prefix.size());
    if (rest.rfind("tmp-", 0) != 0 && rest.rfind("old-", 0) != 0) continue;
    const std::string pid_text = rest.substr(4);
    if (pid_text.empty() || pid_text.size() > 9 || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    std::error_code ec2;
    if (!fs::is_directory(e.path(), ec2) || marker_kind(e.path()).empty()) continue;
    fs::remove_all(e.path(), ec2);
  }
}

}  // namespace

fs::path normalise_output_path(const fs::path& p, const std::string& what) {
  if (p.empty()) throw InputError(what + ": empty path");
  fs::path a = fs::absolute(p).lexically_normal();
  while (!a.has_filename() && a.has_parent_path() && a != a.root_path()) a = a.parent_path();
  if (a == a.root_path()) throw InputError(what + ": '" + p.string() + "' is the root folder");
  std::error_code ec;
  const fs::path cwd = resolved(fs::current_path(ec));
  if (!ec && within(cwd, resolved(a))) {
    throw InputError(what + ": '" + p.string() + "' is the current folder or contains it; give a new folder");
  }
  return a;
}

void check_distinct_outputs(const std::vector<std::pair<std::string, fs::path>>& outputs) {
  std::vector<fs::path> r;
  for (const auto& [what, p] : outputs) r.push_back(resolved(normalise_output_path(p, what)));
  for (size_t i = 0; i < outputs.size(); ++i) {
    for (size_t j = 0; j < outputs.size(); ++j) {
      if (i == j) continue;
      if (r[i] == r[j] && i < j) {
        throw InputError(outputs[i].first + " and " + outputs[j].first + ": the same location (" + r[i].string() +
                         "); give different paths");
      }
      if (r[i] != r[j] && within(r[i], r[j])) {
        throw InputError(outputs[i].first + " (" + r[i].string() + ") lies inside " + outputs[j].first + " (" + r[j].string() +
                         "); give separate paths");
      }
    }
  }
}

bool is_replaceable_output(const fs::path& dir, const std::string& kind) {
  std::error_code ec;
  if (fs::is_symlink(dir, ec) || !fs::is_directory(dir, ec)) return false;
  if (fs::is_empty(dir, ec) && !ec) return true;
  const Marker m = read_marker(dir);
  return m.kind == kind && foreign_entry(dir, m).empty();
}

std::string safe_file_name(const std::string& name) {
  std::string s;
  for (char ch : name.substr(0, 100)) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '.' || ch == '_' ||
                    ch == '-' || ch == '+';
    s += ok ? ch : '_';
  }
  if (s.empty()) s = "_";
  if (s[0] == '.') s[0] = '_';
  return s;
}

StagedDir::StagedDir(const fs::path& target, const std::string& kind, bool force, const std::string& what)
    : target_(normalise_output_path(target, what)), kind_(kind), what_(what) {
  std::error_code ec;
  const std::string shown = what + ": " + target.string();
  const fs::path parent = target_.parent_path();
  const auto st = fs::symlink_status(target_, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st) && !fs::is_symlink(st)) throw InputError(shown + ": exists and is not a folder");
    if (!force && !is_replaceable_output(target_, kind)) {
      const Marker m = read_marker(target_);
      std::string found;
      if (fs::is_symlink(st)) found = "is a symbolic link";
      else if (m.kind.empty()) found = "is a folder breaksim did not write";
      else if (m.kind != kind) found = "is a breaksim '" + m.kind + "' output, not '" + kind + "'";
      else found = "holds a file breaksim did not write (" + foreign_entry(target_, m) + ")";
      throw InputError(shown + ": exists and " + found + "; choose a new folder or add --force to replace it");
    }
  }
  // Create the missing parents one by one, remembering them: a run that fails removes them.
  {
    std::vector<fs::path> missing;
    for (fs::path q = parent; !q.empty() && !fs::exists(fs::symlink_status(q, ec)); q = q.parent_path()) {
      missing.push_back(q);
      if (q == q.root_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      if (!fs::create_directory(*it, ec) || ec) {
        remove_created();
        throw InputError(shown + ": cannot create the parent folder " + it->string() + " (" +
                         (ec ? ec.message() : std::string("failed")) + ")");
      }
      created_.push_back(*it);
    }
  }
  if (!fs::is_directory(parent, ec)) {
    remove_created();
    throw InputError(shown + ": the parent is not a folder");
  }
  if (::access(parent.c_str(), W_OK) != 0) {
    const std::string why = std::strerror(errno);
    remove_created();
    throw InputError(shown + ": the parent folder is not writable (" + why + ")");
  }
  remove_stale_staging(target_);
  staging_ = parent / ("." + target_.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);
  register_staging(staging_);
  if (!fs::create_directory(staging_, ec) || ec) {
    unregister_staging(staging_);
    remove_created();
    throw InputError(shown + ": cannot write here (" + (ec ? ec.message() : std::string("exists")) + ")");
  }
  std::ofstream m(staging_ / kOutputMarker);
  m << marker_text(kind);
  m.close();
  if (!m) {
    fs::remove_all(staging_, ec);
    unregister_staging(staging_);
    remove_created();
    throw InputError(shown + ": cannot write here");
  }
}

StagedDir::~StagedDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
    remove_created();
  }
  unregister_staging(staging_);
}

void StagedDir::remove_created() {
  std::error_code ec;
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) fs::remove(*it, ec);  // only if empty
  created_.clear();
}

fs::path StagedDir::file(const std::string& name) const {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
    throw InputError(what_ + ": '" + name + "' is not a plain file name");
  }
  return staging_ / name;
}

void StagedDir::commit() {
  std::error_code ec;
  {
    // The marker lists what this run wrote: a later run replaces exactly that, nothing else.
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(staging_, ec)) {
      const std::string n = e.path().filename().string();
      if (n != kOutputMarker) files.push_back(n);
    }
    std::sort(files.begin(), files.end());
    write_file_atomic(staging_ / kOutputMarker, marker_text(kind_, files));
  }
  const fs::path old = target_.parent_path() / ("." + target_.filename().string() + ".old-" + std::to_string(::getpid()));
  fs::remove_all(old, ec);
  // The signal thread waits while the renames run: a signal between them would otherwise
  // remove the staging folder after the earlier output was moved aside.
  std::lock_guard<std::mutex> lock(registry_mutex());
  bool moved_old = false;
  if (fs::exists(fs::symlink_status(target_, ec))) {
    fs::rename(target_, old, ec);
    if (ec) throw EnvironmentError(target_.string() + ": cannot move the earlier output aside (" + ec.message() + ")");
    moved_old = true;
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    std::error_code ec2;
    if (moved_old) fs::rename(old, target_, ec2);  // put the earlier output back
    throw EnvironmentError(target_.string() + ": cannot move the results into place (" + ec.message() + ")");
  }
  committed_ = true;
  registry().erase(staging_.string());
  fs::remove_all(old, ec);
}

fs::path check_output_file(const fs::path& path, bool force, const std::string& what) {
  const fs::path p = normalise_output_path(path, what);
  std::error_code ec;
  const auto st = fs::symlink_status(p, ec);
  if (fs::is_directory(st)) throw InputError(what + ": " + path.string() + " is a folder");
  if (fs::exists(st) && !force) {
    throw InputError(what + ": " + path.string() + " exists; choose a new name or add --force to replace it");
  }
  fs::path q = p.parent_path();
  while (!fs::exists(fs::symlink_status(q, ec)) && q != q.root_path()) q = q.parent_path();
  if (!fs::is_directory(q, ec)) throw InputError(what + ": " + path.string() + ": " + q.string() + " is not a folder");
  if (::access(q.c_str(), W_OK) != 0) {
    throw InputError(what + ": " + path.string() + ": " + q.string() + " is not writable (" + std::strerror(errno) + ")");
  }
  return p;
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw EnvironmentError(path.string() + ": cannot write (" + std::strerror(errno) + ")");
    out << text;
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw EnvironmentError(path.string() + ": write failed (disk full?)");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw EnvironmentError(path.string() + ": cannot rename into place (" + ec.message() + ")");
  }
}

void install_signal_cleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) return;
      {
        std::lock_guard<std::mutex> lock(registry_mutex());
        for (const std::string& p : registry()) {
          std::error_code ec;
          fs::remove_all(p, ec);
        }
      }
      std::signal(sig, SIG_DFL);
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, sig);
      pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
      ::raise(sig);
      ::_exit(128 + sig);
    }).detach();
  });
}

std::string read_file_bounded(const fs::path& path, std::size_t max_bytes) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputError(path.string() + ": file not found");
  if (fs::is_directory(st)) throw InputError(path.string() + ": is a folder, not a file");
  if (!fs::is_regular_file(st)) throw InputError(path.string() + ": not a regular file (a device or pipe)");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(path.string() + ": cannot read (" + ec.message() + ")");
  if (size > max_bytes) {
    throw InputError(path.string() + ": file too large (" + std::to_string(size) + " bytes; the limit is " +
                     std::to_string(max_bytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open (" + std::strerror(errno) + ")");
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

}  // namespace breaksim
