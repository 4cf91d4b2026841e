#pragma once
/// \file Numbered PNG frames of a simulation: DIR/frame_000001.png, frame_000002.png, ...
/// Drawing happens on the caller's thread; PNG encoding and writing on a background thread fed
/// by a bounded queue, so the caller waits only when the queue is full.
#include <filesystem>
#include <memory>
#include <string>

#include "render/settings.hpp"
#include "render/snapshot.hpp"

namespace breaksim::render {

/// Options of the frame writer beyond the look of the image.
struct FrameWriterOptions {
  int queue_capacity = 4;         ///< frames waiting for encoding before write() blocks (frames, >= 1)
  int png_compression = 3;        ///< zlib level 0..9 (dimensionless)
  bool remove_old_frames = true;  ///< delete DIR/frame_NNNNNN.png left by an earlier run at construction
  /// Call retain_freed_memory() (process-wide glibc setting) at construction: about 2x faster
  /// drawing where page faults are slow. Set false when embedding in a program that minds.
  bool retain_freed_memory = true;
};

/// Writes one PNG per snapshot. Typical use by the simulation:
///
///     render::FrameWriter frames(out_dir / "frames", settings);  // throws InputError early
///     ... each output step:  frames.write(snapshot);
///     frames.finish();  // waits for the last PNGs; rethrows a write error
class FrameWriter {
public:
  /// Creates `dir` if needed and checks that it is writable; creates the OSMesa context.
  /// Throws InputError (with the folder and the reason) if the folder cannot be created or
  /// written, or if the settings are invalid; std::runtime_error if no GL context can be made.
  FrameWriter(const std::filesystem::path& dir, const RenderSettings& settings, const FrameWriterOptions& options = {});
  /// Waits for queued frames (errors are swallowed here: call finish() to see them).
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  /// Renders `snap` now and queues its PNG; returns the frame number (1, 2, ...). Blocks only
  /// while the queue is full. Throws InputError for a bad snapshot, or if an earlier frame
  /// could not be written.
  int write(const Snapshot& snap);
  /// Waits until every queued frame is on disk; throws InputError if any write failed.
  /// write() must not be called afterwards.
  void finish();

  /// Path of frame number `index` (1-based): dir/frame_000001.png.
  std::filesystem::path frame_path(int index) const;
  /// Frames rendered so far (queued or written).
  int frames_rendered() const;
  const std::filesystem::path& dir() const;
  const RenderSettings& settings() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// File name of frame `index`: "frame_000001.png" (index >= 1).
std::string frame_file_name(int index);

/// Checks that `dir` exists or can be created and that files can be created in it.
/// Throws InputError naming the folder and the reason.
void check_writable_folder(const std::filesystem::path& dir);

/// Assembles DIR/frame_%06d.png into an H.264 video `out` (e.g. out.mp4) at `fps` frames per
/// second with ffmpeg. Throws InputError if ffmpeg is not on PATH ("ffmpeg is not installed ..."),
/// if there is no frame_000001.png, or if ffmpeg fails. The video is written to a temporary
/// name and renamed.
void assemble_video(const std::filesystem::path& dir, const std::filesystem::path& out, double fps = 30.0);

/// Full path of `program` found on PATH, or empty if none.
std::filesystem::path find_on_path(const std::string& program);

}  // namespace breaksim::render
