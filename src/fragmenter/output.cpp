// The cells of every level turned into fragments and fines (internal/output.hpp).
#include "fragmenter/internal/output.hpp"

#include <algorithm>
#include <cmath>

namespace breaksim::fragmenter::detail {

void write_cells(const std::vector<OutCell>& cells, const UnitParent& u, const SizeDistribution& target, const OutputSpec& o,
                 FragmentResult& out) {
  const double Lsize = u.scale;
  double frag_volume = 0.0, fines_cells_volume = 0.0;
  for (const OutCell& oc : cells) {
    out.seeds.push_back(u.centre + u.scale * oc.seed);
    const CellData& cd = *oc.cell;
    if (!oc.fines_cell) {
      out.stats.max_volume_error = std::max(out.stats.max_volume_error, std::abs(cd.volume - oc.target) / oc.target);
    }
    ConvexPolyhedron cell = cd.poly;
    for (Vec3& v : cell.vertices) v = u.centre + u.scale * v;
    const MassProperties mp = mass_properties(cell);
    if (mp.volume < 0) {  // Voro++ face loops the other way round: make them CCW from outside
      for (auto& f : cell.faces) std::reverse(f.begin(), f.end());
    }
    const MassProperties m = mp.volume < 0 ? mass_properties(cell) : mp;
    if (!(m.volume > 0)) continue;  // a numerically empty cell: its round-off goes to the fines
    if (oc.fines_cell) continue;    // the lumped fines region: its volume is in parent - fragments
    // A piece of the parent passes every aperture the parent passes (in the parent's own
    // orientation), so its size is at most the parent's; the box-based sieve size of a slab can
    // exceed it by a few % (the smallest box of the slab is oriented differently).
    const double size = std::min(sieve_size(cell), Lsize);
    if (size < o.d_min) {
      out.fines.sizes.push_back(size);
      out.fines.masses.push_back(o.density * m.volume);
      fines_cells_volume += m.volume;
      continue;
    }
    Fragment fr;
    fr.cell = std::move(cell);
    fr.volume = m.volume;
    fr.mass = o.density * m.volume;
    fr.centroid = m.centroid;
    fr.inertia = o.density * m.inertia_per_density;
    fr.sieve_size = size;
    fr.planned_size = oc.planned_size * u.scale;
    frag_volume += m.volume;
    out.fragments.push_back(std::move(fr));
  }
  // Fines take parent - fragments, so volumes add up to the parent's exactly; the lumped region
  // (and Voro++'s round-off, ~1e-15 of the volume) is what remains after the real fine cells.
  out.fines.volume = out.parent_volume - frag_volume;
  out.fines.mass = o.density * out.fines.volume;
  const double lumped = out.fines.volume - fines_cells_volume;
  out.fines.lumped_cells = o.lumped_cells;
  if (o.lumped_cells > 0 && lumped > 0) {
    out.fines.lumped_mass = o.density * lumped;
    const int K2 = o.fines_classes;
    for (int k = 0; k < K2; ++k) {
      out.fines.sizes.push_back(target.size_at(o.fines_percent * (k + 0.5) / K2));
      out.fines.masses.push_back(out.fines.lumped_mass / K2);
    }
  }
}

}  // namespace breaksim::fragmenter::detail
