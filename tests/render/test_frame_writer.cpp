// Frame writer: numbered frames, early folder checks, background encoding, video assembly.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/error.hpp"
#include "render/demo_scene.hpp"
#include "render/frame_writer.hpp"
#include "render/png_io.hpp"

namespace breaksim::render {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("breaksim_test_frames_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

RenderSettings small() {
  RenderSettings st;
  st.width = 160;
  st.height = 96;
  return st;
}

TEST(FrameWriter, WritesNumberedFrames) {
  TempDir tmp;
  const fs::path dir = tmp.path / "frames" / "run1";  // created on demand
  DemoSceneOptions o;
  o.fragments = 10;
  FrameWriterOptions fo;
  fo.queue_capacity = 1;  // the caller must wait for the encoder at times
  {
    FrameWriter w(dir, small(), fo);
    for (int i = 1; i <= 5; ++i) {
      o.time = i * 1e-4;
      EXPECT_EQ(w.write(make_demo_snapshot(o)), i);
    }
    EXPECT_EQ(w.frames_rendered(), 5);
    w.finish();
  }
  EXPECT_EQ(frame_file_name(1), "frame_000001.png");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().extension(), ".png") << e.path() << ": no temporary file left";
  }
  EXPECT_EQ(files, 5);
  for (int i = 1; i <= 5; ++i) {
    const Image img = read_png(dir / frame_file_name(i));
    EXPECT_EQ(img.width, 160);
    EXPECT_EQ(img.height, 96);
  }
  // Successive frames differ (the time label changes).
  EXPECT_NE(read_png(dir / frame_file_name(1)).pixels, read_png(dir / frame_file_name(2)).pixels);
}

TEST(FrameWriter, DestructorFlushesAndOldFramesAreRemoved) {
  TempDir tmp;
  std::ofstream(tmp.path / "frame_000007.png") << "stale";
  std::ofstream(tmp.path / "notes.txt") << "kept";
  {
    FrameWriter w(tmp.path, small());
    w.write(make_demo_snapshot({}));
  }
  EXPECT_TRUE(fs::exists(tmp.path / "frame_000001.png"));
  EXPECT_FALSE(fs::exists(tmp.path / "frame_000007.png"));
  EXPECT_TRUE(fs::exists(tmp.path / "notes.txt"));
}

void expect_input_error_naming(const fs::path& dir) {
  try {
    FrameWriter w(dir, small());
    ADD_FAILURE() << "no error for " << dir;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frames folder"), std::string::npos) << e.what();
  }
}

TEST(FrameWriter, UnwritableFolderIsReportedAtConstruction) {
  TempDir tmp;
  std::ofstream(tmp.path / "a_file") << "x";
  expect_input_error_naming(tmp.path / "a_file" / "frames");  // under a regular file
  expect_input_error_naming(tmp.path / "a_file");             // a file, not a folder
  expect_input_error_naming("/proc/breaksim_frames");         // a pseudo file system
  if (::geteuid() != 0) {                                     // root writes anywhere
    fs::create_directories(tmp.path / "ro");
    fs::permissions(tmp.path / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    expect_input_error_naming(tmp.path / "ro");
    fs::permissions(tmp.path / "ro", fs::perms::owner_all);
  }
}

TEST(FrameWriter, BadSettingsAndSnapshotsAreInputErrors) {
  TempDir tmp;
  RenderSettings st = small();
  st.height = 5;
  EXPECT_THROW(FrameWriter(tmp.path, st), InputError);
  FrameWriterOptions fo;
  fo.queue_capacity = 0;
  EXPECT_THROW(FrameWriter(tmp.path, small(), fo), InputError);
  FrameWriter w(tmp.path, small());
  Snapshot bad = make_demo_snapshot({});
  bad.bodies[0].shape.faces[0][0] = -1;
  EXPECT_THROW(w.write(bad), InputError);
  EXPECT_EQ(w.frames_rendered(), 0);
  w.finish();
}

TEST(FrameWriter, AssembleVideoWithoutFfmpegIsAnEnvironmentError) {
  TempDir tmp;
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", (tmp.path / "empty-bin").c_str(), 1);
  try {
    assemble_video(tmp.path, tmp.path / "out.mp4");
    ADD_FAILURE() << "no error";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("ffmpeg is not installed"), std::string::npos) << e.what();
  }
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(find_on_path("sh").empty());
}

TEST(FrameWriter, AssembleVideoWithFfmpegIfPresent) {
  if (find_on_path("ffmpeg").empty()) GTEST_SKIP() << "ffmpeg is not installed";
  TempDir tmp;
  {
    FrameWriter w(tmp.path, small());
    for (int i = 0; i < 3; ++i) w.write(make_demo_snapshot({}));
    w.finish();
  }
  assemble_video(tmp.path, tmp.path / "out.mp4", 10);
  EXPECT_GT(fs::file_size(tmp.path / "out.mp4"), 0u);
}

}  // namespace
}  // namespace breaksim::render
