#pragma once
/// \file Internal to the fragmenter (src/fragmenter only, and its tests): the power-cell levels
/// of fragment(), the seams after the plane cuts: seed layout, the weight fit (semi-discrete
/// optimal transport), the coarse level (the largest planned fragments and one rest cell at the
/// impact) and the fine level (the rest cut into the finer fragments and the lumped fines cells).
/// Unit-size coordinates (parent sieve size 1), volumes in L^3.
#include <optional>
#include <utility>
#include <vector>

#include "core/random.hpp"
#include "fragmenter/fragmenter.hpp"
#include "fragmenter/internal/region.hpp"
#include "fragmenter/internal/tessellation.hpp"

namespace breaksim::fragmenter::detail {

/// Seeds, weights and target volumes of one level, in cell order.
struct Layout {
  std::vector<Vec3> seeds;
  std::vector<double> w;       ///< power weights (unit length^2)
  std::vector<double> target;  ///< target volumes (unit length^3)
};

/// Options of one weight fit.
struct FitOptions {
  int max_newton = 0;            ///< Newton steps
  double rel_tol = 0.05;         ///< stop when every cell is within rel_tol * V + abs_tol
  double abs_tol = 0.0;          ///< unit length^3
  double step_face_limit = 2.0;  ///< FragmenterSettings::step_face_limit
  double own_cell_margin = 0.8;  ///< FragmenterSettings::own_cell_margin
};

/// Seeds for cells of the given target volumes inside the region, largest first (best-candidate
/// placement: far from the seeds already placed, relative to the radii, and at the distance from
/// the impact that the cell's volume rank gives it, weighted by `beta`). A cell's distance from
/// the impact is that of its "shell": the volume of the smaller cells (plus `inner_volume`, a
/// region kept next to the impact) as a half-ball around it. `fixed` seeds (with their
/// equivalent radii) are already there and are kept apart from. Weights start at rho^2.
Layout make_layout(const Region& region, const Vec3& inside_point, const std::vector<double>& target, double inner_volume,
                   const Vec3& impact, double beta, Rng& rng, const std::vector<std::pair<Vec3, double>>& fixed = {});

/// Lowers weights until every seed lies inside its own power cell: w_j - w_i <= c d_ij^2 for
/// every pair (c < 1). Weights only decrease. False if it did not settle within its sweeps.
bool make_seeds_own_cells(const std::vector<Vec3>& s, std::vector<double>& w, double c);

/// Damped Newton on the power weights of `L` (its targets): a step is accepted only if no cell
/// empties and the residual drops, else it is halved. `tessellations` counts the passes; `warm`
/// skips the initial own-cell bound (a refit from fitted weights). Cells are extracted.
Tessellation fit_weights(Tessellator& tess, Layout& L, const FitOptions& o, int& tessellations, bool warm = false);

/// A point inside `r` next to the impact point: the impact pulled toward `centre` (a point
/// inside) by about `depth`, further if needed, at least `inset` inside every plane.
Vec3 point_near(const Region& r, const Vec3& impact, const Vec3& centre, double depth, double inset);

/// The coarse level of a plan.
struct CoarseLevel {
  /// Coarse fragments: the first K planned ones; K <= 0: no coarse level (too few fragments).
  int K = 0;
  Layout layout;                    ///< K coarse seeds, then the rest seed (K > 0)
  Tessellation cells;               ///< the fitted cells: K coarse ones, then the rest cell (K > 0)
  std::optional<Region> rest;       ///< the rest cell as a region; unset if the level is dropped (rest cell empty)
  Vec3 rest_inside = Vec3::Zero();  ///< the rest cell's centroid (when `rest` is set)
  int tessellations = 0;            ///< Voro++ passes
  long long cells_computed = 0;     ///< cells computed over the passes
};

/// The coarse level over `region` when the plan has more than 1.5 coarse_cells fragments: the
/// largest coarse_cells planned fragments and one rest cell (the remaining volume) seeded next to
/// the impact are fitted (`fit`), then coarse_size_rounds size corrections. `slab_seed`, if given
/// and inside the region (1e-3) away from the rest seed, replaces the largest fragment's seed.
CoarseLevel fit_coarse_level(const Region& region, const Vec3& region_inside, const std::vector<PlannedFragment>& plan,
                             const Vec3& impact, const std::optional<Vec3>& slab_seed, const FragmenterSettings& st,
                             const FitOptions& fit, Rng& rng);

/// The fine level.
struct FineLevel {
  Layout layout;          ///< one seed per target, in the targets' order
  Tessellation cells;     ///< the fitted cells
  int tessellations = 0;  ///< Voro++ passes
  long long cells_computed = 0;
};

/// The fine level: `targets` (the finer fragments' volumes, then the lumped fines cells'),
/// scaled to fill `region` exactly, laid out around the impact and fitted (`fit`). Throws
/// InputError if cells_before + the targets exceed max_cells.
FineLevel fit_fine_level(const Region& region, const Vec3& region_inside, std::vector<double> targets, const Vec3& impact,
                         double impact_refinement, const FitOptions& fit, int cells_before, int max_cells, Rng& rng);

}  // namespace breaksim::fragmenter::detail
