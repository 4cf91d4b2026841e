#pragma once
/// \file VTK output of drop snapshots: one XML PolyData file (.vtp) per snapshot time with
/// every lane's bodies as convex polygons, and a `bodies.vtp.series` file that ParaView opens
/// as a time series. Cell data: id, parent, generation, lane, size_m, absorbed_energy_J_per_kg.
#include <filesystem>
#include <vector>

#include "sim/drop.hpp"

namespace breaksim::scene {

/// Lane display offset: lanes in a grid of 8 columns, `spacing` apart (unit: m).
Vec3 lane_offset(int lane, double spacing);

/// Writes snapshots[lane][k] grouped by k into `dir` (which must exist). Files are written
/// under temporary names and renamed. Throws EnvironmentError on write failure.
void write_vtk_series(const std::filesystem::path& dir, const std::vector<std::vector<sim::LaneSnapshot>>& snapshots,
                      double spacing);

}  // namespace breaksim::scene
