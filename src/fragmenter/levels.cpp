// The power-cell levels of fragment() (internal/levels.hpp): seed layout, weight fit, the
// coarse level and the fine level.
#include "fragmenter/internal/levels.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.hpp"

namespace breaksim::fragmenter::detail {
namespace {

// Point uniformly inside the region, at least `inset` inside every face plane (rejection from
// the bounding box); `fallback` (a point known to be inside) if none is found.
Vec3 sample_inside(const Region& u, Rng& rng, double inset, const Vec3& fallback) {
  for (int tries = 0; tries < 10000; ++tries) {
    Vec3 x;
    for (int a = 0; a < 3; ++a) x[a] = u.lo[a] + (u.hi[a] - u.lo[a]) * uniform_open01(rng);
    bool in = true;
    for (const Plane& pl : u.planes) in = in && pl.n.dot(x) <= pl.d - inset;
    if (in) return x;
  }
  return fallback;
}

// Best-candidate placement: cell i (equivalent radius rho) prefers candidates far from the
// seeds already placed (relative to the radii) and at the distance D from the impact point at
// which its volume rank puts it (small cells near the impact, large far away), weighted by beta.
class Placer {
public:
  Placer(const Region& u, const Vec3& inside_point, const Vec3& impact, double beta, Rng& rng)
      : u_(u), in_(inside_point), q_(impact), beta_(beta), rng_(rng) {}

  /// A seed already placed, of equivalent radius rho.
  void add(const Vec3& x, double rho) {
    px_.push_back(x.x());
    py_.push_back(x.y());
    pz_.push_back(x.z());
    rad_.push_back(rho);
  }

  /// min(1.5, min_j |x - x_j| / (rho + rho_j)) over the seeds placed, bitwise as that loop: the
  /// squared ratios (no square root, the compiler vectorises them) find the smallest, and the
  /// exact ratio is taken of the seeds within rounding of it.
  double separation(const Vec3& x, double rho) {
    const size_t m = rad_.size();
    ratio2_.resize(m);
    double qmin = INFINITY;
    for (size_t j = 0; j < m; ++j) {
      const double dx = x.x() - px_[j], dy = x.y() - py_[j], dz = x.z() - pz_[j];
      const double s = rho + rad_[j];
      ratio2_[j] = (dx * dx + dy * dy + dz * dz) / (s * s);
      qmin = ratio2_[j] < qmin ? ratio2_[j] : qmin;
    }
    double sep = 1.5;
    if (!(qmin * (1 - 1e-9) < 2.25)) return sep;  // every ratio is at least 1.5
    for (size_t j = 0; j < m; ++j) {
      if (ratio2_[j] > qmin * (1 + 1e-9)) continue;
      sep = std::min(sep, (x - Vec3(px_[j], py_[j], pz_[j])).norm() / (rho + rad_[j]));
    }
    return sep;
  }

  Vec3 place(double rho, double D) {
    Vec3 best = in_;
    double best_score = -1e300;
    const double inset = std::clamp(0.3 * rho, 1e-4, 0.05);
    for (int c = 0; c < 12; ++c) {
      const Vec3 x = sample_inside(u_, rng_, inset, in_);
      const double sep = separation(x, rho);
      if (sep * rho < 10 * kMinSeedDistance) continue;
      const double score = std::min(sep, 1.0) - beta_ * std::abs((x - q_).norm() - D) / (rho + D + 0.05);
      if (score > best_score) {
        best_score = score;
        best = x;
      }
    }
    if (best_score == -1e300) best = sample_inside(u_, rng_, 1e-4, in_);
    add(best, rho);
    return best;
  }

private:
  const Region& u_;
  Vec3 in_, q_;
  double beta_;
  Rng& rng_;
  std::vector<double> px_, py_, pz_, rad_;  // the seeds placed and their radii
  std::vector<double> ratio2_;              // separation's squared ratios
};

// Scaled volume residual: <= 1 when every cell is within tolerance.
double fit_error(const Tessellation& t, const std::vector<double>& T, double rel, double abs) {
  double e = 0.0;
  for (size_t i = 0; i < T.size(); ++i) e = std::max(e, std::abs(t.cells[i].volume - T[i]) / (rel * T[i] + abs));
  return e;
}

double residual_norm(const Tessellation& t, const std::vector<double>& T) {
  double s = 0.0;
  for (size_t i = 0; i < T.size(); ++i) s += (T[i] - t.cells[i].volume) * (T[i] - t.cells[i].volume);
  return std::sqrt(s);
}

}  // namespace

Layout make_layout(const Region& region, const Vec3& inside_point, const std::vector<double>& target, double inner_volume,
                   const Vec3& impact, double beta, Rng& rng, const std::vector<std::pair<Vec3, double>>& fixed) {
  Layout L;
  L.target = target;
  const int n = static_cast<int>(target.size());
  std::vector<int> asc(n);
  std::iota(asc.begin(), asc.end(), 0);
  std::stable_sort(asc.begin(), asc.end(), [&](int a, int b) { return target[a] < target[b]; });
  std::vector<double> D(n);
  double W = inner_volume;
  for (int i : asc) {
    D[i] = std::cbrt(3.0 * (W + 0.5 * target[i]) / (2.0 * kPi));
    W += target[i];
  }
  Placer placer(region, inside_point, impact, beta, rng);
  for (const auto& [x, rho] : fixed) placer.add(x, rho);
  L.seeds.resize(n);
  L.w.resize(n);
  for (auto it = asc.rbegin(); it != asc.rend(); ++it) {
    const double rho = equivalent_radius(target[*it]);
    L.seeds[*it] = placer.place(rho, D[*it]);
    L.w[*it] = rho * rho;
  }
  return L;
}

// Lowers weights until every seed lies strictly inside its own power cell: w_j - w_i <= c d_ij^2
// for every pair (c < 1). Then no cell can be empty (its seed is inside it and inside the
// region), so no pass is spent on a guess that empties cells. Weights only decrease, one pair
// at a time (a shortest-path-like relaxation, in sweeps until nothing changes); pairs farther
// apart than sqrt((max w - min w) / c) cannot bind and are skipped via a sort on x.
// A sweep after the first checks again only the pairs that can bind now: a pair that did not
// bind at its check in the last sweep, and neither of whose weights changed since, still does
// not (the same values, the same test), so only pairs with a weight changed since then, or
// new in the reach, are checked, in the plain loop's order. The updates, so the weights, are
// bitwise those of the plain double loop over every pair in every sweep; it stops at the
// first sweep that changes no weight (the next would compute the same).
// Returns false if it did not settle within the sweeps (the caller falls back to shrinking).
bool make_seeds_own_cells(const std::vector<Vec3>& s, std::vector<double>& w, double c) {
  const int n = static_cast<int>(s.size());
  if (n == 0) return true;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return s[a].x() < s[b].x(); });
  // The seeds and weights in that order, one array per quantity. (dx^2 + dy^2) + dz^2 below is
  // the order in which Eigen 3.4 sums (s_i - s_j).squaredNorm() of a Vector3d (a packet of two,
  // then the third); test Levels.OwnCellRelaxationIsThePlainDoubleLoop checks the weights
  // against that plain loop bit for bit.
  std::vector<double> x(n), y(n), z(n), ws(n);
  for (int a = 0; a < n; ++a) {
    const Vec3& p = s[static_cast<size_t>(order[a])];
    x[a] = p.x();
    y[a] = p.y();
    z[a] = p.z();
    ws[a] = w[static_cast<size_t>(order[a])];
  }
  // Changes are numbered from 1; stamp[k]: the number of k's last change (0: none). changed[m]
  // is the seed of change m + 1. row_start[a]: the number of changes before row a began in the
  // last sweep; row_end[a]: the end of its candidates then.
  std::vector<size_t> stamp(n, 0), row_start(n, 0);
  std::vector<int> row_end(n, -1);
  std::vector<int> changed;
  // One pair, as the plain loop; true if w_a changed. An update that leaves the weight as it
  // was is no change: w_i + lim can read back as w_j - w_i > lim by one rounding, and the plain
  // loop then "changed" the same value in every sweep up to the last one.
  auto set = [&](int k, double v) {
    if (v == ws[k]) return false;
    ws[k] = v;
    changed.push_back(k);
    stamp[k] = changed.size();
    return true;
  };
  auto relax = [&](int a, int b) {
    const double dx = x[a] - x[b], dy = y[a] - y[b], dz = z[a] - z[b];
    const double lim = c * (dx * dx + dy * dy + dz * dz);
    if (ws[b] - ws[a] > lim) {
      set(b, ws[a] + lim);
    } else if (ws[a] - ws[b] > lim) {
      return set(a, ws[b] + lim);
    }
    return false;
  };
  std::vector<int> recheck;
  bool settled = false;
  for (int sweep = 0; sweep < 50 && !settled; ++sweep) {
    const auto [mn, mx] = std::minmax_element(ws.begin(), ws.end());
    const double reach = std::sqrt(std::max(0.0, (*mx - *mn) / c));
    const size_t changes_before = changed.size();
    for (int a = 0; a < n; ++a) {
      // The candidates: the seeds after a closer than `reach` along x (x is sorted).
      const int end = static_cast<int>(
          std::partition_point(x.begin() + a + 1, x.end(), [&](double xb) { return xb - x[a] < reach; }) - x.begin());
      const size_t since = row_start[a];
      const int old_end = row_end[a];
      row_start[a] = changed.size();
      row_end[a] = end;
      if (sweep == 0 || stamp[a] > since) {
        for (int b = a + 1; b < end; ++b) relax(a, b);
        continue;
      }
      // Only the pairs with b changed since, or beyond the last sweep's candidates.
      recheck.clear();
      for (size_t m = since; m < changed.size(); ++m) {
        const int b = changed[m];
        if (b > a && b < std::min(end, old_end)) recheck.push_back(b);
      }
      for (int b = std::max(a + 1, old_end); b < end; ++b) recheck.push_back(b);
      std::sort(recheck.begin(), recheck.end());
      recheck.erase(std::unique(recheck.begin(), recheck.end()), recheck.end());
      for (const int b : recheck) {
        if (relax(a, b)) {
          // w_a changed: every later pair of the row can bind again.
          for (int later = b + 1; later < end; ++later) relax(a, later);
          break;
        }
      }
    }
    settled = changed.size() == changes_before;
  }
  for (int a = 0; a < n; ++a) w[static_cast<size_t>(order[a])] = ws[a];
  return settled;
}

Tessellation fit_weights(Tessellator& tess, Layout& L, const FitOptions& o, int& tessellations, bool warm) {
  const int n = static_cast<int>(L.seeds.size());
  if (o.own_cell_margin > 0 && !warm) make_seeds_own_cells(L.seeds, L.w, o.own_cell_margin);
  Tessellation t = tess.run(L.seeds, &L.w, true);
  ++tessellations;
  // An initial guess that still empties a cell is shrunk toward the plain Voronoi diagram (never empty).
  for (int shrink = 0; t.empty > 0 && shrink < 4; ++shrink) {
    for (double& w : L.w) w *= shrink == 3 ? 0.0 : 0.25;
    t = tess.run(L.seeds, &L.w, true);
    ++tessellations;
  }
  for (int it = 0; it < o.max_newton; ++it) {
    if (fit_error(t, L.target, o.rel_tol, o.abs_tol) <= 1.0) break;
    std::vector<Eigen::Triplet<double>> trip;
    std::vector<double> diag(n, 0.0);
    for (int i = 0; i < n; ++i) {
      const CellData& cd = t.cells[i];
      for (size_t k = 0; k < cd.nbr.size(); ++k) {
        const int j = cd.nbr[k];
        if (j < 0 || j == i || j >= n) continue;
        const double c = 0.25 * cd.area[k] / (L.seeds[i] - L.seeds[j]).norm();  // half of A/(2d): both sides add
        trip.emplace_back(i, j, -c);
        trip.emplace_back(j, i, -c);
        diag[i] += c;
        diag[j] += c;
      }
    }
    double dmax = 0.0, dsum = 0.0;
    int dn = 0;
    for (double d : diag) {
      dmax = std::max(dmax, d);
      if (d > 0) {
        dsum += d;
        ++dn;
      }
    }
    const double dmean = dn ? dsum / dn : 1.0;
    for (int i = 0; i < n; ++i) trip.emplace_back(i, i, (diag[i] > 0 ? diag[i] : dmean) + 1e-9 * dmax);
    Eigen::SparseMatrix<double> H(n, n);
    H.setFromTriplets(trip.begin(), trip.end());
    Eigen::VectorXd r(n);
    for (int i = 0; i < n; ++i) r[i] = L.target[i] - t.cells[i].volume;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd dw = solver.solve(r);
    if (!dw.allFinite()) break;
    const double r0 = residual_norm(t, L.target);
    // Predicted step bound: the face between neighbours i and j moves by (dw_j - dw_i) / (2 d_ij)
    // into cell i; a step that moves a face by more than `step_face_limit` of the cell's
    // equivalent radius would likely empty or invert it, so the step starts shorter instead of
    // being found by halving (each halving is a pass).
    double alpha = 1.0;
    if (o.step_face_limit > 0) {
      for (int i = 0; i < n; ++i) {
        const CellData& cd = t.cells[i];
        if (!(cd.volume > 0)) continue;
        const double ri = equivalent_radius(cd.volume);
        for (int j : cd.nbr) {
          if (j < 0 || j == i || j >= n) continue;
          const double shift = (dw[j] - dw[i]) / (2.0 * (L.seeds[i] - L.seeds[j]).norm());
          if (alpha * shift > o.step_face_limit * ri) alpha = o.step_face_limit * ri / shift;
        }
      }
    }
    bool accepted = false;
    for (int ls = 0; ls < 6 && !accepted; ++ls, alpha *= 0.5) {
      std::vector<double> w2 = L.w;
      for (int i = 0; i < n; ++i) w2[i] += alpha * dw[i];
      Tessellation t2 = tess.run(L.seeds, &w2, true);
      ++tessellations;
      if (t2.empty <= t.empty && residual_norm(t2, L.target) < (1.0 - 0.25 * alpha) * r0) {
        L.w = std::move(w2);
        t = std::move(t2);
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  return t;
}

Vec3 point_near(const Region& r, const Vec3& impact, const Vec3& centre, double depth, double inset) {
  const double dist = (impact - centre).norm();
  double t = dist > 0 ? std::clamp(depth / dist, 0.02, 1.0) : 1.0;
  for (int k = 0; k < 40; ++k, t = std::min(1.0, 1.5 * t)) {
    const Vec3 p = impact + t * (centre - impact);
    if (inside(r, p, inset)) return p;
    if (t >= 1.0) break;
  }
  return centre;
}

CoarseLevel fit_coarse_level(const Region& region, const Vec3& region_inside, const std::vector<PlannedFragment>& plan,
                             const Vec3& impact, const std::optional<Vec3>& slab_seed, const FragmenterSettings& st,
                             const FitOptions& fit, Rng& rng) {
  CoarseLevel out;
  const int nF = static_cast<int>(plan.size());
  // Two power levels when there are many fragments: the `coarse_cells` largest and one "rest"
  // cell at the impact are fitted first (few cells: cheap passes); the rest cell is then cut
  // into the finer fragments and the fines cells.
  int K = (st.coarse_cells > 0 && nF > st.coarse_cells + st.coarse_cells / 2) ? st.coarse_cells : 0;
  K = std::min(K, nF - 1);
  out.K = K;
  if (K <= 0) return out;
  double rest = region.volume;
  std::vector<double> coarse;
  for (int j = 0; j < K; ++j) {
    coarse.push_back(plan[j].volume);
    rest -= plan[j].volume;
  }
  const double rho_rest = equivalent_radius(rest);
  const Vec3 rest_seed = point_near(region, impact, region_inside, 0.7 * rho_rest, 1e-3);
  Layout& L0 = out.layout;
  L0 = make_layout(region, region_inside, coarse, rest, impact, st.impact_refinement, rng, {{rest_seed, rho_rest}});
  // The largest fragment, when planned near the parent's size, is a slab across the parent's
  // shortest axis on the side away from the impact (the caller's `slab_seed`): only a cut across
  // the thinnest direction leaves a piece as wide as the parent in its two larger extents.
  if (slab_seed) {
    const Vec3& x = *slab_seed;
    if (inside(region, x, 1e-3) && (x - rest_seed).norm() > 1e-3) L0.seeds[0] = x;
  }
  L0.seeds.push_back(rest_seed);
  L0.w.push_back(rho_rest * rho_rest);
  L0.target.push_back(rest);
  check_seeds(region, L0.seeds);
  Tessellator tess0(region);
  Tessellation& T0 = out.cells;
  T0 = fit_weights(tess0, L0, fit, out.tessellations);
  // Size correction of the coarse cells (cheap: few cells): a cell whose sieve size came out
  // off its planned size gets the volume that, at its present shape, has the planned size;
  // the coarse cells together keep their volume, the rest cell keeps its own.
  for (int round = 0; round < st.coarse_size_rounds && T0.empty == 0; ++round) {
    double before = 0.0, after = 0.0;
    std::vector<double> want(K);
    for (int j = 0; j < K; ++j) {
      const double sz = sieve_size(T0.cells[j].poly);
      want[j] = T0.cells[j].volume * std::pow(plan[j].size / sz, 3.0);
      before += T0.cells[j].volume;
      after += want[j];
    }
    for (int j = 0; j < K; ++j) L0.target[j] = want[j] * before / after;
    L0.target[K] = region.volume - before;
    T0 = fit_weights(tess0, L0, fit, out.tessellations, /*warm=*/true);
  }
  out.cells_computed = tess0.cells_computed();
  if (T0.cells[K].volume > 0) out.rest = region_of_cell(T0.cells[K].poly, out.rest_inside);
  return out;
}

FineLevel fit_fine_level(const Region& region, const Vec3& region_inside, std::vector<double> targets, const Vec3& impact,
                         double impact_refinement, const FitOptions& fit, int cells_before, int max_cells, Rng& rng) {
  FineLevel out;
  {
    const double sum = std::accumulate(targets.begin(), targets.end(), 0.0);
    for (double& v : targets) v *= region.volume / sum;  // the targets fill the region exactly
  }
  out.layout = make_layout(region, region_inside, targets, 0.0, impact, impact_refinement, rng);
  check_seeds(region, out.layout.seeds);
  if (cells_before + static_cast<int>(out.layout.seeds.size()) > max_cells) {
    throw InputError("fragmenter: more cells than max_cells");
  }
  Tessellator tess1(region);
  out.cells = fit_weights(tess1, out.layout, fit, out.tessellations);
  out.cells_computed = tess1.cells_computed();
  return out;
}

}  // namespace breaksim::fragmenter::detail
