#pragma once
/// \file Internal to the fragmenter (src/fragmenter only, and its tests): the last seam of
/// fragment(): the cells of every level turned into SI fragments with exact mass properties,
/// the cells below d_min and the lumped fines region into the fines record.
#include <vector>

#include "core/size_distribution.hpp"
#include "fragmenter/fragmenter.hpp"
#include "fragmenter/internal/setup.hpp"
#include "fragmenter/internal/tessellation.hpp"

namespace breaksim::fragmenter::detail {

/// One cell of the final tessellation (a plane cut, a coarse cell or a fine cell).
struct OutCell {
  const CellData* cell;  ///< the cell (unit coordinates); must outlive write_cells
  Vec3 seed;             ///< its seed, or a plane cut's centroid (unit coordinates)
  double target;         ///< its target volume (unit: L^3)
  bool fines_cell;       ///< a cell of the lumped fines region
  double planned_size;   ///< the plan's size (unit: L); 0 for fines cells
};

/// What the output needs besides the cells.
struct OutputSpec {
  double density = 0.0;        ///< (unit: kg/m^3)
  double d_min = 0.0;          ///< (unit: m)
  int lumped_cells = 0;        ///< cells of the lumped fines region (FragmentSetup::lumped_cells)
  double fines_percent = 0.0;  ///< the target's mass % passing d_min (FragmentSetup::fines_percent)
  int fines_classes = 1;       ///< equal-mass entries of the lumped fines mass
};

/// Appends every cell's seed (SI) to out.seeds and its fragment to out.fragments (cells with a
/// positive volume, not fines cells, sieve size at least d_min; sizes clamped at the parent's
/// L = u.scale; face loops made CCW from outside), and sets out.stats.max_volume_error and
/// out.fines. out.parent_volume must be set: fines.volume = parent_volume - sum of fragment
/// volumes, so volumes add up exactly; the real fine cells keep their sizes and masses; the rest
/// of the fines volume (the lumped region and the round-off) is recorded, if lumped_cells > 0,
/// as fines_classes equal masses at the target's quantiles below d_min.
void write_cells(const std::vector<OutCell>& cells, const UnitParent& u, const SizeDistribution& target, const OutputSpec& o,
                 FragmentResult& out);

}  // namespace breaksim::fragmenter::detail
