#pragma once
/// \file PNG frames (and an optional video) of a drop run, from the lanes' snapshots.
#include <filesystem>
#include <vector>

#include "render/settings.hpp"
#include "render/snapshot.hpp"
#include "sim/drop.hpp"

namespace breaksim::cli {

/// Renders snapshot k of every lane into one frame (lanes laid out in the VTK grid, `spacing`
/// apart, on one grey anvil), k = 0, 1, ...; a lane that ended early keeps its last state.
/// Returns the number of frames. PNG encoding runs on the FrameWriter's thread.
int write_drop_frames(const std::filesystem::path& dir, const render::RenderSettings& settings,
                      const std::vector<std::vector<sim::LaneSnapshot>>& snapshots, double spacing);

/// The renderer's view of one time across lanes.
render::Snapshot drop_snapshot(const std::vector<std::vector<sim::LaneSnapshot>>& snapshots, size_t k, double spacing);

}  // namespace breaksim::cli
