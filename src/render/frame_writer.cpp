#include "render/frame_writer.hpp"

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fcntl.h>
#include <mutex>
#include <regex>
#include <csignal>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "core/error.hpp"
#include "render/gl_backend.hpp"
#include "render/png_io.hpp"
#include "render/scene_builder.hpp"

extern char** environ;

namespace breaksim::render {
namespace fs = std::filesystem;

std::string frame_file_name(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%06d.png", index);
  return buf;
}

void check_writable_folder(const fs::path& dir) {
  const std::string name = "frames folder " + dir.string();
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw InputError(name + ": exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw InputError(name + ": cannot be created (" + ec.message() + ")");
  if (!fs::is_directory(dir, ec)) throw InputError(name + ": cannot be created");
  // Creating a file is the only reliable test (permissions, read-only mounts, /proc, quotas).
  const fs::path probe = dir / (".breaksim-write-test-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) throw InputError(name + ": is not writable (" + std::strerror(errno) + ")");
  ::close(fd);
  fs::remove(probe, ec);
}

struct FrameWriter::Impl {
  fs::path dir;
  RenderSettings settings;
  FrameWriterOptions options;
  std::unique_ptr<GlRenderer> renderer;
  RenderScene scene;  // reused from frame to frame
  int next_index = 1;

  std::mutex mu;
  std::condition_variable cv_not_full, cv_not_empty;
  std::deque<std::pair<int, Image>> queue;
  bool stopping = false;  // guarded by mu
  bool finished = false;  // caller's thread only
  std::string error;      // first write error
  std::thread worker;

  void run() {
    for (;;) {
      std::pair<int, Image> job;
      {
        std::unique_lock lock(mu);
        cv_not_empty.wait(lock, [&] { return stopping || !queue.empty(); });
        if (queue.empty()) return;
        job = std::move(queue.front());
        queue.pop_front();
      }
      cv_not_full.notify_one();
      std::string err;
      try {
        write_png(dir / frame_file_name(job.first), job.second, options.png_compression);
      } catch (const std::exception& e) {
        err = e.what();
      }
      {
        std::lock_guard lock(mu);
        if (!err.empty() && error.empty()) error = err;
      }
    }
  }

  void rethrow_error() {
    std::lock_guard lock(mu);
    if (!error.empty()) throw InputError("frame writer: " + error);
  }

  void stop() {
    {
      std::lock_guard lock(mu);
      stopping = true;
    }
    cv_not_empty.notify_all();
    if (worker.joinable()) worker.join();
  }
};

FrameWriter::FrameWriter(const fs::path& dir, const RenderSettings& settings, const FrameWriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  validate(settings);
  if (options.queue_capacity < 1) throw InputError("frame writer: queue_capacity must be >= 1");
  if (options.png_compression < 0 || options.png_compression > 9) throw InputError("frame writer: png_compression must be 0..9");
  check_writable_folder(dir);
  Impl& m = *impl_;
  m.dir = dir;
  m.settings = settings;
  m.options = options;
  if (options.remove_old_frames) {
    static const std::regex kFrame(R"(frame_\d{6}\.png)");
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_regular_file() && std::regex_match(e.path().filename().string(), kFrame)) fs::remove(e.path(), ec);
  }
  if (options.retain_freed_memory) render::retain_freed_memory();
  m.renderer = std::make_unique<GlRenderer>(settings.width, settings.height, settings.supersample);
  m.worker = std::thread([&m] { m.run(); });
}

FrameWriter::~FrameWriter() {
  if (impl_) impl_->stop();
}

int FrameWriter::write(const Snapshot& snap) {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("FrameWriter::write after finish()");
  m.rethrow_error();
  build_scene(snap, m.settings, m.scene);
  Image img = m.renderer->render(m.scene);
  const int index = m.next_index++;
  {
    std::unique_lock lock(m.mu);
    m.cv_not_full.wait(lock, [&] { return static_cast<int>(m.queue.size()) < m.options.queue_capacity; });
    m.queue.emplace_back(index, std::move(img));
  }
  m.cv_not_empty.notify_one();
  return index;
}

void FrameWriter::finish() {
  impl_->finished = true;
  impl_->stop();
  impl_->rethrow_error();
}

fs::path FrameWriter::frame_path(int index) const { return impl_->dir / frame_file_name(index); }
int FrameWriter::frames_rendered() const { return impl_->next_index - 1; }
const fs::path& FrameWriter::dir() const { return impl_->dir; }
const RenderSettings& FrameWriter::settings() const { return impl_->settings; }

fs::path find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::string p = path;
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = p.find(':', start);
    const std::string d = p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!d.empty()) {
      const fs::path cand = fs::path(d) / program;
      if (::access(cand.c_str(), X_OK) == 0 && !fs::is_directory(cand)) return cand;
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

void assemble_video(const fs::path& dir, const fs::path& out, double fps) {
  const fs::path ffmpeg = find_on_path("ffmpeg");
  if (ffmpeg.empty())
    throw EnvironmentError("ffmpeg is not installed (not found on PATH): cannot assemble " + out.string() +
                           "; the frames are in " + dir.string() + " (install it with: apt-get install ffmpeg)");
  if (!(fps > 0 && fps <= 1000)) throw InputError("assemble_video: fps must be in (0, 1000]");
  if (!fs::exists(dir / frame_file_name(1))) throw InputError("assemble_video: no " + (dir / frame_file_name(1)).string());
  std::error_code mk;
  fs::create_directories(out.parent_path(), mk);  // checked before the run (check_output_file)
  const fs::path tmp =
      out.parent_path() / ("." + out.stem().string() + ".tmp-" + std::to_string(::getpid()) + out.extension().string());
  const std::string rate = std::to_string(fps), pattern = (dir / "frame_%06d.png").string();
  std::vector<std::string> args = {ffmpeg.string(),
                                   "-y",
                                   "-loglevel",
                                   "error",
                                   "-framerate",
                                   rate,
                                   "-i",
                                   pattern,
                                   "-vf",
                                   "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",
                                   "libx264",
                                   "-pix_fmt",
                                   "yuv420p",
                                   tmp.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  // ffmpeg gets an empty signal mask: the caller may block SIGINT/SIGTERM for its cleanup thread.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  const int spawned = posix_spawn(&pid, ffmpeg.c_str(), nullptr, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  if (spawned != 0) throw EnvironmentError("assemble_video: cannot start " + ffmpeg.string());
  int status = 0;
  waitpid(pid, &status, 0);
  std::error_code ec;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(tmp, ec);
    throw EnvironmentError("assemble_video: ffmpeg failed (exit status " +
                           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
  fs::rename(tmp, out, ec);
  if (ec) throw EnvironmentError(out.string() + ": cannot rename into place (" + ec.message() + ")");
}

}  // namespace breaksim::render
