#include "cli/drop_frames.hpp"

#include <algorithm>

#include "render/frame_writer.hpp"
#include "scene/vtk_output.hpp"

namespace breaksim::cli {

render::Snapshot drop_snapshot(const std::vector<std::vector<sim::LaneSnapshot>>& snaps, size_t k, double spacing) {
  render::Snapshot s;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (size_t l = 0; l < snaps.size(); ++l) {
    if (snaps[l].empty()) continue;
    const sim::LaneSnapshot& ls = snaps[l][std::min(k, snaps[l].size() - 1)];
    if (k < snaps[l].size()) s.time = std::max(s.time, ls.time);
    const Vec3 off = scene::lane_offset(static_cast<int>(l), spacing);
    lo = lo.cwiseMin(off);
    hi = hi.cwiseMax(off);
    for (const sim::BodyView& b : ls.bodies) {
      render::BodyState r;
      r.shape = b.local_shape;
      r.rotation = b.rotation;
      r.translation = b.position + off;
      // Ids unique across lanes: an original particle is its lane number, so fragments
      // (coloured by parent_id) take their original particle's colour and legend entry.
      const std::int64_t lane = static_cast<std::int64_t>(l);
      r.id = b.parent < 0 ? lane : static_cast<std::int64_t>(snaps.size()) + lane * 1000000 + b.id;
      r.parent_id = b.parent < 0 ? -1 : lane;
      r.generation = b.generation;
      r.sieve_size = b.size;
      r.absorbed_energy = b.absorbed_specific_energy;
      s.bodies.push_back(std::move(r));
    }
  }
  if (lo.x() <= hi.x()) {
    render::AnvilState a;
    const Vec3 c = 0.5 * (lo + hi);
    a.half_extents = Vec3(0.5 * (hi.x() - lo.x()) + 0.5 * spacing, 0.5 * (hi.y() - lo.y()) + 0.5 * spacing, 0.1 * spacing);
    a.translation = Vec3(c.x(), c.y(), -a.half_extents.z());
    s.anvil = a;
  }
  return s;
}

int write_drop_frames(const std::filesystem::path& dir, const render::RenderSettings& settings,
                      const std::vector<std::vector<sim::LaneSnapshot>>& snaps, double spacing) {
  size_t nt = 0;
  for (const auto& l : snaps) nt = std::max(nt, l.size());
  render::FrameWriter frames(dir, settings);
  for (size_t k = 0; k < nt; ++k) frames.write(drop_snapshot(snaps, k, spacing));
  frames.finish();
  return static_cast<int>(nt);
}

}  // namespace breaksim::cli
