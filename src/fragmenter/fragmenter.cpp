#include "fragmenter/fragmenter.hpp"

#include <voro++.hh>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <memory>
#include <sstream>

#include "core/error.hpp"

namespace breaksim::fragmenter {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Seeds closer than this (unit-size coordinates) are near-duplicates (Voro++ tolerance ~1e-11).
constexpr double kMinSeedDistance = 1e-6;
/// Seeds must lie at least this far inside every face plane (unit-size coordinates).
constexpr double kSeedInset = 1e-9;
/// Hard bound of the cell count accepted by any entry point, whatever the settings.
constexpr int kMaxCellsHard = 200000;

using Rng = std::mt19937_64;  // the standard fixes its sequence: same seed, same numbers everywhere

// Uniform in (0, 1) from 53 random bits.
double uniform01(Rng& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }

struct Plane {
  Vec3 n;     // outward unit normal
  double d;   // n . x <= d inside
};

// The parent normalised to unit sieve size about its centroid: unit = (real - centre) / scale.
struct UnitParent {
  ConvexPolyhedron poly;
  std::vector<Plane> planes;
  Vec3 lo, hi;
  Vec3 centre = Vec3::Zero();
  double scale = 1.0;
  double volume = 0.0;
};

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

void check_parent(const ConvexPolyhedron& p) {
  const std::string why = check_convex_polyhedron(p, 1e-9);
  if (!why.empty()) throw InputError("fragmenter: invalid parent polyhedron: " + why);
}

UnitParent normalise(const ConvexPolyhedron& p) {
  check_parent(p);
  UnitParent u;
  u.centre = mass_properties(p).centroid;
  u.scale = sieve_size(p);
  if (!(u.scale > 0) || !std::isfinite(u.scale)) throw InputError("fragmenter: parent has no size");
  u.poly = p;
  for (Vec3& v : u.poly.vertices) v = (v - u.centre) / u.scale;
  for (size_t f = 0; f < u.poly.faces.size(); ++f) {
    Plane pl;
    face_plane(u.poly, f, pl.n, pl.d);
    if (!pl.n.allFinite()) continue;  // a degenerate face carries no plane
    bool dup = false;
    for (const Plane& q : u.planes) dup = dup || (q.n.dot(pl.n) > 1 - 1e-12 && std::abs(q.d - pl.d) < 1e-12);
    if (!dup) u.planes.push_back(pl);
  }
  bounds(u.poly, u.lo, u.hi);
  u.volume = mass_properties(u.poly).volume;
  return u;
}

// Every check that keeps Voro++ away from exit(): finite seeds strictly inside the parent, no
// near-duplicates, a bounded count.
void check_seeds(const UnitParent& u, const std::vector<Vec3>& s) {
  if (s.empty()) throw InputError("fragmenter: no seeds");
  if (s.size() > static_cast<size_t>(kMaxCellsHard)) {
    throw InputError("fragmenter: " + std::to_string(s.size()) + " seeds exceed the bound of " +
                     std::to_string(kMaxCellsHard));
  }
  for (size_t i = 0; i < s.size(); ++i) {
    if (!s[i].allFinite()) throw InputError("fragmenter: seed " + std::to_string(i) + " is not finite");
    for (const Plane& pl : u.planes) {
      if (!(pl.n.dot(s[i]) - pl.d < -kSeedInset)) {
        throw InputError("fragmenter: seed " + std::to_string(i) + " is not strictly inside the parent");
      }
    }
  }
  std::vector<int> order(s.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return s[a].x() < s[b].x(); });
  for (size_t a = 0; a < order.size(); ++a) {
    for (size_t b = a + 1; b < order.size() && s[order[b]].x() - s[order[a]].x() < kMinSeedDistance; ++b) {
      if ((s[order[a]] - s[order[b]]).norm() < kMinSeedDistance) {
        throw InputError("fragmenter: seeds " + std::to_string(order[a]) + " and " + std::to_string(order[b]) +
                         " are closer than 1e-6 of the parent size");
      }
    }
  }
}

struct CellData {
  double volume = 0.0;      // Voro++ volume, unit coordinates; 0 = empty cell
  std::vector<int> nbr;     // neighbour id per face (>= 0: another cell; < 0: parent face)
  std::vector<double> area; // area per face
  ConvexPolyhedron poly;    // unit coordinates, filled when extracting
};

struct Tessellation {
  std::vector<CellData> cells;
  int empty = 0;
};

// Voro++ passes over one parent: box container around the parent, every cell clipped by the
// parent's face planes (nplane, relative to the seed, skipped when the plane cannot reach the
// cell). The radical container is built once per seed count and reused (clear + put): building
// it costs about as much as a tenth of a pass (its search tables).
// weights == nullptr: plain Voronoi (container); else radical (container_poly, r = sqrt(w - min w)).
class Tessellator {
public:
  explicit Tessellator(const UnitParent& u) : u_(u) {
    lo_ = u.lo - Vec3::Constant(1e-3);
    hi_ = u.hi + Vec3::Constant(1e-3);
  }

  Tessellation run(const std::vector<Vec3>& seeds, const std::vector<double>* weights, bool extract) {
    const int n = static_cast<int>(seeds.size());
    Tessellation t;
    t.cells.resize(n);
    if (weights) {
      if (!poly_ || n != poly_n_) {
        int nx, ny, nz;
        grid(n, nx, ny, nz);
        poly_ = std::make_unique<voro::container_poly>(lo_.x(), hi_.x(), lo_.y(), hi_.y(), lo_.z(), hi_.z(), nx, ny, nz,
                                                       false, false, false, 8);
        poly_n_ = n;
      } else {
        poly_->clear();
      }
      const double wmin = *std::min_element(weights->begin(), weights->end());
      for (int i = 0; i < n; ++i) poly_->put(i, seeds[i].x(), seeds[i].y(), seeds[i].z(), std::sqrt((*weights)[i] - wmin));
      compute(*poly_, t, extract);
    } else {
      int nx, ny, nz;
      grid(n, nx, ny, nz);
      voro::container con(lo_.x(), hi_.x(), lo_.y(), hi_.y(), lo_.z(), hi_.z(), nx, ny, nz, false, false, false, 8);
      for (int i = 0; i < n; ++i) con.put(i, seeds[i].x(), seeds[i].y(), seeds[i].z());
      compute(con, t, extract);
    }
    for (const CellData& cd : t.cells) t.empty += cd.volume > 0 ? 0 : 1;
    return t;
  }

private:
  void grid(int n, int& nx, int& ny, int& nz) const {
    const Vec3 ext = hi_ - lo_;
    const double per = std::cbrt(n / (5.0 * ext.prod()));  // about 5 seeds per block
    auto blocks = [&](double e) { return std::clamp(static_cast<int>(e * per + 0.5), 1, 64); };
    nx = blocks(ext.x());
    ny = blocks(ext.y());
    nz = blocks(ext.z());
  }

  template <class Con>
  void compute(Con& con, Tessellation& t, bool extract) {
    voro::c_loop_all vl(con);
    if (!vl.start()) return;
    do {
      const int id = vl.pid();
      double x, y, z;
      vl.pos(x, y, z);
      CellData& cd = t.cells[id];
      if (!con.compute_cell(c_, vl)) continue;
      const Vec3 s(x, y, z);
      const double mrs = c_.max_radius_squared();  // (2 R)^2, R = farthest vertex from the seed
      bool alive = true;
      for (size_t f = 0; f < u_.planes.size() && alive; ++f) {
        const Plane& pl = u_.planes[f];
        const double h = pl.d - pl.n.dot(s);
        if (4.0 * h * h >= mrs && h > 0) continue;  // the whole cell is inside this face plane
        alive = c_.nplane(pl.n.x(), pl.n.y(), pl.n.z(), 2.0 * h, -1 - static_cast<int>(f));
      }
      if (!alive) continue;
      cd.volume = c_.volume();
      if (!(cd.volume > 0)) {
        cd.volume = 0.0;
        continue;
      }
      c_.neighbors(cd.nbr);
      c_.face_areas(cd.area);
      if (extract) {
        c_.vertices(x, y, z, verts_);
        c_.face_vertices(fverts_);
        cd.poly.vertices.resize(verts_.size() / 3);
        for (size_t k = 0; k < cd.poly.vertices.size(); ++k) {
          cd.poly.vertices[k] = Vec3(verts_[3 * k], verts_[3 * k + 1], verts_[3 * k + 2]);
        }
        cd.poly.faces.clear();
        for (size_t k = 0; k < fverts_.size();) {
          const int m = fverts_[k++];
          cd.poly.faces.emplace_back(fverts_.begin() + k, fverts_.begin() + k + m);
          k += m;
        }
      }
    } while (vl.inc());
  }

  const UnitParent& u_;
  Vec3 lo_, hi_;
  std::unique_ptr<voro::container_poly> poly_;
  int poly_n_ = -1;
  voro::voronoicell_neighbor c_;
  std::vector<double> verts_;
  std::vector<int> fverts_;
};

// Target fragments per size class. The classes are the sieve intervals of the evaluation
// series (sqrt(2) from L down to d_min, plus L/10 so that t10 is a class boundary). Class c
// holds the target mass M_c = P(b_c) - P(a_c); it is cut into n_c fragments of the class's
// geometric-mean size x_c, n_c = round(M_c V0 / (k_c x_c^3)), with k_c the volume / sieve
// size^3 of a cell (measured on the previous pass). A fragment only has to land inside its
// class (a factor sqrt(2) in size) for the sieve analysis to match.
struct Targets {
  std::vector<double> volume;  // unit coordinates, coarse to fine
  std::vector<int> cls;        // class of each fragment
};

struct Classes {
  std::vector<double> lo, hi, mass;  // unit sizes; mass as a fraction of the parent
};

Classes make_classes(const SizeDistribution& target, double L, const std::vector<double>& sieve_unit) {
  std::vector<double> e = sieve_unit;  // descending, ends at d
  e.push_back(0.1);
  std::sort(e.begin(), e.end(), std::greater<double>());
  e.erase(std::unique(e.begin(), e.end(), [](double x, double y) { return std::abs(x - y) < 1e-12; }), e.end());
  while (!e.empty() && e.back() < sieve_unit.back() * (1 - 1e-12)) e.pop_back();  // L/10 below d_min
  Classes c;
  for (size_t k = 0; k + 1 < e.size(); ++k) {
    c.hi.push_back(e[k]);
    c.lo.push_back(e[k + 1]);
    c.mass.push_back(std::max(0.0, target.passing(e[k] * L) - target.passing(e[k + 1] * L)) / 100.0);
  }
  return c;
}

Targets class_targets(const Classes& c, double V0, const std::vector<double>& k_cls, int max_fragments, Rng& rng) {
  const size_t nc = c.mass.size();
  std::vector<double> n(nc, 0.0);
  double total = 0.0;
  for (size_t k = 0; k < nc; ++k) {
    if (!(c.mass[k] > 0)) continue;
    const double x = std::sqrt(c.lo[k] * c.hi[k]);
    n[k] = std::max(1.0, std::round(c.mass[k] * V0 / (k_cls[k] * x * x * x)));
    total += n[k];
  }
  // Over the budget: fewer, larger fragments in every class.
  if (total > max_fragments) {
    for (double& v : n) v = v > 0 ? std::max(1.0, std::floor(v * max_fragments / total)) : 0.0;
  }
  Targets t;
  for (size_t k = 0; k < nc; ++k) {
    const int m = static_cast<int>(n[k]);
    if (m == 0) continue;
    std::vector<double> w(m);
    double sw = 0.0;
    for (double& x : w) sw += (x = 0.75 + 0.5 * uniform01(rng));  // +-25 % spread in volume
    for (int i = 0; i < m; ++i) {
      t.volume.push_back(c.mass[k] * V0 * w[i] / sw);
      t.cls.push_back(static_cast<int>(k));
    }
  }
  return t;
}

// Point uniformly inside the parent, at least `inset` inside every face plane.
Vec3 sample_inside(const UnitParent& u, Rng& rng, double inset) {
  for (int tries = 0; tries < 10000; ++tries) {
    Vec3 x;
    for (int a = 0; a < 3; ++a) x[a] = u.lo[a] + (u.hi[a] - u.lo[a]) * uniform01(rng);
    bool in = true;
    for (const Plane& pl : u.planes) in = in && pl.n.dot(x) <= pl.d - inset;
    if (in) return x;
  }
  return Vec3::Zero();  // the centroid: inside any convex parent
}

// Surface point of the parent along `dir` from the centroid (unit coordinates).
Vec3 surface_point(const UnitParent& u, const Vec3& dir) {
  double t = 1e300;
  for (const Plane& pl : u.planes) {
    const double c = pl.n.dot(dir);
    if (c > 1e-12) t = std::min(t, pl.d / c);
  }
  return t * dir;
}

struct Layout {
  std::vector<Vec3> seeds;
  std::vector<double> w;       // power weights (unit length^2)
  std::vector<double> target;  // target volumes (unit length^3)
  int n_fragments = 0;         // cells [0, n_fragments) are fragments, the rest the fines region
};

// Best-candidate placement: cell i (equivalent radius rho) prefers candidates far from the
// seeds already placed (relative to the radii) and at the distance from the impact point at
// which its volume rank puts it (small cells near the impact, large far away), weighted by beta.
class Placer {
public:
  Placer(const UnitParent& u, const Vec3& impact, double beta, Rng& rng)
      : u_(u), q_(impact), beta_(beta), rng_(rng) {}

  /// A seed already placed, of equivalent radius rho.
  void add(const Vec3& x, double rho) {
    pos_.push_back(x);
    rad_.push_back(rho);
  }

  Vec3 place(double rho, double D) {
    Vec3 best = Vec3::Zero();
    double best_score = -1e300;
    const double inset = std::clamp(0.3 * rho, 1e-4, 0.05);
    for (int c = 0; c < 12; ++c) {
      const Vec3 x = sample_inside(u_, rng_, inset);
      double sep = 1.5;
      for (size_t j = 0; j < pos_.size(); ++j) sep = std::min(sep, (x - pos_[j]).norm() / (rho + rad_[j]));
      if (sep * rho < 10 * kMinSeedDistance) continue;
      const double score = std::min(sep, 1.0) - beta_ * std::abs((x - q_).norm() - D) / (rho + D + 0.05);
      if (score > best_score) {
        best_score = score;
        best = x;
      }
    }
    if (best_score == -1e300) best = sample_inside(u_, rng_, inset);
    pos_.push_back(best);
    rad_.push_back(rho);
    return best;
  }

private:
  const UnitParent& u_;
  Vec3 q_;
  double beta_;
  Rng& rng_;
  std::vector<Vec3> pos_;
  std::vector<double> rad_;
};

double equivalent_radius(double v) { return std::cbrt(3.0 * v / (4.0 * kPi)); }

// Lays out seeds for fragment targets plus `nf` fines cells of volume vf each.
Layout make_layout(const UnitParent& u, const Targets& t, int nf, double vf, const Vec3& impact, double beta,
                   Rng& rng, const Layout* existing = nullptr) {
  Layout L;
  L.n_fragments = static_cast<int>(t.volume.size());
  L.target = t.volume;
  for (int i = 0; i < nf; ++i) L.target.push_back(vf);
  const int n = static_cast<int>(L.target.size());
  // Distance from the impact of each cell's "shell": cumulative volume of the smaller cells as
  // a half-ball around the impact point.
  std::vector<int> asc(n);
  std::iota(asc.begin(), asc.end(), 0);
  std::stable_sort(asc.begin(), asc.end(), [&](int a, int b) { return L.target[a] < L.target[b]; });
  std::vector<double> D(n);
  double W = 0.0;
  for (int i : asc) {
    D[i] = std::cbrt(3.0 * (W + 0.5 * L.target[i]) / (2.0 * kPi));
    W += L.target[i];
  }
  Placer placer(u, impact, beta, rng);
  if (existing) {
    for (size_t i = 0; i < existing->seeds.size(); ++i) placer.add(existing->seeds[i], equivalent_radius(existing->target[i]));
  }
  L.seeds.resize(n);
  L.w.resize(n);
  for (auto it = asc.rbegin(); it != asc.rend(); ++it) {
    const double rho = equivalent_radius(L.target[*it]);
    L.seeds[*it] = placer.place(rho, D[*it]);
    L.w[*it] = rho * rho;
  }
  return L;
}

// Lowers weights until every seed lies strictly inside its own power cell: w_j - w_i <= c d_ij^2
// for every pair (c < 1). Then no cell can be empty (its seed is inside it and inside the
// parent), so no pass is spent on a guess that empties cells. Weights only decrease, one pair
// at a time (a shortest-path-like relaxation, a few sweeps); pairs farther apart than
// sqrt((max w - min w) / c) cannot bind and are skipped via a sort on x.
// Returns false if it did not settle within the sweeps (the caller falls back to shrinking).
bool make_seeds_own_cells(const std::vector<Vec3>& s, std::vector<double>& w, double c) {
  const int n = static_cast<int>(s.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return s[a].x() < s[b].x(); });
  for (int sweep = 0; sweep < 50; ++sweep) {
    const auto [mn, mx] = std::minmax_element(w.begin(), w.end());
    const double reach = std::sqrt(std::max(0.0, (*mx - *mn) / c));
    bool changed = false;
    for (int a = 0; a < n; ++a) {
      const int i = order[a];
      for (int b = a + 1; b < n && s[order[b]].x() - s[i].x() < reach; ++b) {
        const int j = order[b];
        const double lim = c * (s[i] - s[j]).squaredNorm();
        if (w[j] - w[i] > lim) {
          w[j] = w[i] + lim;
          changed = true;
        } else if (w[i] - w[j] > lim) {
          w[i] = w[j] + lim;
          changed = true;
        }
      }
    }
    if (!changed) return true;
  }
  return false;
}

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

// Damped Newton on the power weights (semi-discrete optimal transport): dV_i/dw_j = -A_ij/(2 d_ij)
// for neighbours, dV_i/dw_i = sum_j A_ij/(2 d_ij). A step is accepted only if no cell empties and
// the residual drops; otherwise it is halved.
// `start`, if given, is the tessellation at the current seeds and weights (saves one pass).
// With `extract_last` every pass extracts the cells' polyhedra (cheap next to computing them),
// so the accepted one needs no extra pass.
Tessellation fit_weights(const UnitParent& u, Tessellator& tess, Layout& L, const FragmenterSettings& st, int& tessellations,
                         bool extract_last, const Tessellation* start = nullptr) {
  const int n = static_cast<int>(L.seeds.size());
  const double abs_tol = st.volume_abs_tolerance * u.volume;
  Tessellation t;
  bool has_polys = false;  // whether t holds the cells' polyhedra
  if (start) {
    t = *start;
    has_polys = true;
  } else {
    if (st.own_cell_margin > 0) make_seeds_own_cells(L.seeds, L.w, st.own_cell_margin);
    t = tess.run(L.seeds, &L.w, extract_last);
    ++tessellations;
    has_polys = extract_last;
  }
  // An initial guess that still empties a cell is shrunk toward the plain Voronoi diagram (never empty).
  for (int shrink = 0; t.empty > 0 && shrink < 4; ++shrink) {
    for (double& w : L.w) w *= shrink == 3 ? 0.0 : 0.25;
    t = tess.run(L.seeds, &L.w, extract_last);
    ++tessellations;
    has_polys = extract_last;
  }
  for (int it = 0; it < st.max_newton_iterations; ++it) {
    if (fit_error(t, L.target, st.volume_tolerance, abs_tol) <= 1.0) break;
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
      if (d > 0) { dsum += d; ++dn; }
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
    bool accepted = false;
    // Predicted step bound: the face between neighbours i and j moves by (dw_j - dw_i) / (2 d_ij)
    // into cell i; a step that moves a face by more than `step_face_limit` of the cell's
    // equivalent radius would likely empty or invert it, so the step starts shorter instead of
    // being found by halving (each halving is a pass).
    double alpha = 1.0;
    if (st.step_face_limit > 0) {
      for (int i = 0; i < n; ++i) {
        const CellData& cd = t.cells[i];
        if (!(cd.volume > 0)) continue;
        const double ri = equivalent_radius(cd.volume);
        for (int j : cd.nbr) {
          if (j < 0 || j == i || j >= n) continue;
          const double shift = (dw[j] - dw[i]) / (2.0 * (L.seeds[i] - L.seeds[j]).norm());
          if (alpha * shift > st.step_face_limit * ri) alpha = st.step_face_limit * ri / shift;
        }
      }
    }
    for (int ls = 0; ls < 6 && !accepted; ++ls, alpha *= 0.5) {
      std::vector<double> w2 = L.w;
      for (int i = 0; i < n; ++i) w2[i] += alpha * dw[i];
      Tessellation t2 = tess.run(L.seeds, &w2, extract_last);
      ++tessellations;
      if (t2.empty <= t.empty && residual_norm(t2, L.target) < (1.0 - 0.25 * alpha) * r0) {
        L.w = std::move(w2);
        t = std::move(t2);
        has_polys = extract_last;
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  if (extract_last && !has_polys) {
    t = tess.run(L.seeds, &L.w, true);
    ++tessellations;
  }
  return t;
}

// Sieve analysis of the unit-size cells of a tessellation: max error (points) of fragments +
// lumped fines against the target, used to keep the best shape pass.
double unit_psd_error(const Tessellation& t, const Layout& L, const std::vector<double>& sieve_unit,
                      const std::vector<double>& target_at, const std::vector<double>& weight, double d_unit,
                      std::vector<double>& sizes) {
  std::vector<double> sz, ms;
  sizes.assign(L.seeds.size(), 0.0);
  for (size_t i = 0; i < L.seeds.size(); ++i) {
    const CellData& cd = t.cells[i];
    if (!(cd.volume > 0)) continue;
    const bool fine = static_cast<int>(i) >= L.n_fragments;
    sizes[i] = fine ? 0.0 : sieve_size(cd.poly);
    sz.push_back(fine ? 0.5 * d_unit : sizes[i]);
    ms.push_back(cd.volume);
  }
  const std::vector<double> p = passing_of(sieve_unit, sz, ms);
  double e = 0.0;
  for (size_t k = 0; k < p.size(); ++k) e = std::max(e, weight[k] * std::abs(p[k] - target_at[k]));
  return e;
}

// Size-class correction: with each cell's shape held fixed, a cell of volume V has the sieve
// size s (V / V_now)^(1/3). Coordinate descent over the fragment cells (coarse first) tries
// moving each one to its class's lower edge, middle or upper edge (5 % inside), the other
// fragments scaled to keep the total, and keeps a move when the predicted sieve error drops.
// Sets the new target volumes; returns the predicted error (points).
double correct_volumes(const Tessellation& t, Layout& L, const std::vector<double>& sizes, const std::vector<int>& frag_cls,
                       const Classes& cls, const std::vector<double>& sieve_unit, const std::vector<double>& target_at,
                       const std::vector<double>& weight, double V0) {
  const int nF = L.n_fragments;
  std::vector<int> live;
  std::vector<double> V(nF, 0.0);
  double fixed = 0.0;  // fines cells and empty or sizeless cells: pass every sieve >= d
  for (int i = 0; i < static_cast<int>(L.seeds.size()); ++i) {
    const double v = t.cells[i].volume;
    if (i < nF && v > 0 && sizes[i] > 0) {
      live.push_back(i);
      V[i] = v;
    } else {
      fixed += v;
    }
  }
  std::sort(live.begin(), live.end(), [&](int a, int b) { return V[a] > V[b]; });
  // Predicted size of every live cell at volumes W: S[i] = sizes[i] (W[i] / V[i])^(1/3).
  std::vector<double> W = V, S = sizes;
  auto error = [&](int changed, double w_changed, double s_changed, double scale_others) {
    const double grow = std::cbrt(scale_others);
    double e = 0.0;
    for (size_t k = 0; k < sieve_unit.size(); ++k) {
      double pass = fixed;
      for (int i : live) {
        if (i == changed) {
          if (s_changed <= sieve_unit[k]) pass += w_changed;
        } else if (S[i] * grow <= sieve_unit[k]) {
          pass += W[i] * scale_others;
        }
      }
      e = std::max(e, weight[k] * std::abs(100.0 * pass / V0 - target_at[k]));
    }
    return e;
  };
  double total = 0.0;
  for (int i : live) total += W[i];
  double best = error(-1, 0.0, 0.0, 1.0);
  for (int sweep = 0; sweep < 2; ++sweep) {
    bool moved = false;
    for (int i : live) {
      const int c = frag_cls[i];
      const double want[3] = {cls.lo[c] * 1.05, std::sqrt(cls.lo[c] * cls.hi[c]), cls.hi[c] / 1.05};
      for (double sw : want) {
        const double wi = W[i] * std::pow(sw / S[i], 3.0);
        if (!(wi < 0.9 * total)) continue;
        const double scale = (total - wi) / (total - W[i]);
        const double e = error(i, wi, sw, scale);
        if (e < best - 1e-9) {
          best = e;
          const double grow = std::cbrt(scale);
          for (int j : live) {
            if (j == i) continue;
            W[j] *= scale;
            S[j] *= grow;
          }
          W[i] = wi;
          S[i] = sw;
          moved = true;
          break;
        }
      }
    }
    if (!moved) break;
  }
  for (int i : live) L.target[i] = W[i];
  return best;
}

std::vector<double> psd_sieves(double L, double d_min) {
  std::vector<double> s = sqrt2_sieve_series(L, d_min);
  if (s.back() > d_min * (1 + 1e-9)) s.push_back(d_min);
  return s;
}

}  // namespace

FragmentResult fragment(const FragmentRequest& rq, const FragmenterSettings& st) {
  // ---- validation: every check before Voro++ is reached ----
  if (!(rq.density > 0) || !std::isfinite(rq.density)) throw InputError("fragmenter: density must be positive");
  if (!(st.d_min > 0) || !std::isfinite(st.d_min)) throw InputError("fragmenter: d_min must be positive");
  if (!(st.impact_refinement >= 0) || !std::isfinite(st.impact_refinement)) {
    throw InputError("fragmenter: impact_refinement must be >= 0");
  }
  if (st.max_cells < 2 || st.max_cells > kMaxCellsHard) {
    throw InputError("fragmenter: max_cells must be in [2, " + std::to_string(kMaxCellsHard) + "]");
  }
  if (!(st.volume_tolerance > 0) || !(st.volume_abs_tolerance > 0) || st.max_newton_iterations < 0 ||
      st.shape_passes < 1 || st.correction_rounds < 0 || !(st.target_error >= 0) || st.fines_cells < 1 || st.fines_classes < 1 ||
      !(st.own_cell_margin >= 0 && st.own_cell_margin < 1) ||
      !(st.step_face_limit >= 0)) {
    throw InputError("fragmenter: fit settings out of range");
  }
  const UnitParent u = normalise(rq.parent);
  const double Lsize = u.scale;
  if (!(st.d_min < Lsize)) {
    throw InputError("fragmenter: d_min (" + num(st.d_min) + " m) must be below the parent size (" + num(Lsize) + " m)");
  }
  if (rq.target.passing(Lsize * (1 + 1e-6)) < 100.0 - 1e-9) {
    throw InputError("fragmenter: the target distribution extends above the parent size (" + num(Lsize) + " m)");
  }
  Vec3 impact;
  if (rq.impact_point) {
    if (!rq.impact_point->allFinite()) throw InputError("fragmenter: impact point is not finite");
    impact = (*rq.impact_point - u.centre) / u.scale;
    for (const Plane& pl : u.planes) {
      if (pl.n.dot(impact) - pl.d > 0.05) throw InputError("fragmenter: impact point is outside the parent");
    }
  } else {
    // Default contact: where the parent rests on its flattest side (along the shortest principal axis).
    const PrincipalFrame f = principal_frame(mass_properties(u.poly).inertia_per_density);
    impact = surface_point(u, -f.axes.col(2));
  }

  FragmentResult out;
  const MassProperties parent_mp = mass_properties(rq.parent);
  out.parent_volume = parent_mp.volume;
  out.parent_mass = rq.density * parent_mp.volume;
  out.parent_size = Lsize;

  // ---- targets ----
  const double d = st.d_min / Lsize;
  const double Pf = rq.target.passing(st.d_min);
  const int nf = Pf > 1e-3 ? st.fines_cells : 0;  // below 0.001 % the fines mass is not realised as cells
  const double vf = nf ? Pf / 100.0 * u.volume / nf : 0.0;
  const int max_fragments = std::max(1, st.max_cells - nf);
  const std::vector<double> sieves = psd_sieves(Lsize, st.d_min);
  // Objective: the max weighted error (points) over the evaluation series and L/10 (t10), unit
  // sizes. t10 weighs 4: its accuracy goal (0.5 points) is a quarter of the sieves' (2 points).
  std::vector<double> sieve_unit, target_at, weight;
  for (double s : sieves) {
    sieve_unit.push_back(s / Lsize);
    target_at.push_back(rq.target.passing(s));
    weight.push_back(1.0);
  }
  if (0.1 * Lsize > st.d_min) {
    sieve_unit.push_back(0.1);
    target_at.push_back(rq.target.passing(0.1 * Lsize));
    weight.push_back(4.0);
  }

  Rng rng(rq.seed);
  Tessellator tess(u);
  const Classes cls = make_classes(rq.target, Lsize, std::vector<double>(sieve_unit.begin(), sieve_unit.begin() + sieves.size()));
  const double k0 = 0.4;  // initial volume / sieve size^3 of a cell (measured afterwards)
  std::vector<double> k_cls(cls.mass.size(), k0);
  Layout best_layout;
  Tessellation best_t;
  double best_err = 1e300;
  Layout L;
  std::vector<int> frag_cls;
  for (int pass = 0; pass < st.shape_passes; ++pass) {
    {
      // Pass 0: assumed shape factor; later passes: fresh layouts with the measured shape factors.
      const Targets tg = class_targets(cls, u.volume, k_cls, max_fragments, rng);
      L = make_layout(u, tg, nf, vf, impact, st.impact_refinement, rng);
      frag_cls = tg.cls;
    }
    // Targets sum exactly to the parent's (unit) volume.
    const double sum = std::accumulate(L.target.begin(), L.target.end(), 0.0);
    for (double& v : L.target) v *= u.volume / sum;
    check_seeds(u, L.seeds);
    if (static_cast<int>(L.seeds.size()) > st.max_cells) throw InputError("fragmenter: more cells than max_cells");

    Tessellation t = fit_weights(u, tess, L, st, out.stats.tessellations, true);
    std::vector<double> sizes;
    double err = unit_psd_error(t, L, sieve_unit, target_at, weight, d, sizes);
    const std::vector<double> sizes0 = sizes;
    const Tessellation t0 = t;
    const Layout L0 = L;
    for (int round = 0;; ++round) {
      if (err < best_err) {
        best_err = err;
        best_layout = L;
        best_t = t;
      }
      if (best_err <= st.target_error || round >= st.correction_rounds) break;
      correct_volumes(t, L, sizes, frag_cls, cls, sieve_unit, target_at, weight, u.volume);
      t = fit_weights(u, tess, L, st, out.stats.tessellations, true, &t);
      err = unit_psd_error(t, L, sieve_unit, target_at, weight, d, sizes);
    }
    if (best_err <= st.target_error) break;
    if (pass == 0) {
      // Measured shape factor per class (median), or the overall median for a class without cells.
      std::vector<std::vector<double>> per(cls.mass.size());
      std::vector<double> all;
      for (int i = 0; i < L0.n_fragments; ++i) {
        if (!(t0.cells[i].volume > 0) || !(sizes0[i] > 0)) continue;
        const double k = t0.cells[i].volume / (sizes0[i] * sizes0[i] * sizes0[i]);
        per[frag_cls[i]].push_back(k);
        all.push_back(k);
      }
      auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
      };
      const double kall = all.empty() ? k0 : median(all);
      for (size_t k = 0; k < per.size(); ++k) k_cls[k] = per[k].empty() ? kall : median(per[k]);
    }
  }

  // ---- results in SI ----
  const Layout& B = best_layout;
  const Tessellation& T = best_t;
  out.stats.cells = static_cast<int>(B.seeds.size());
  out.stats.empty_cells = T.empty;
  for (const Vec3& s : B.seeds) out.seeds.push_back(u.centre + u.scale * s);
  double frag_volume = 0.0, fines_cells_volume = 0.0;
  for (int i = 0; i < static_cast<int>(B.seeds.size()); ++i) {
    const CellData& cd = T.cells[i];
    if (!(cd.volume > 0)) continue;
    if (i < B.n_fragments) {
      out.stats.max_volume_error = std::max(out.stats.max_volume_error, std::abs(cd.volume - B.target[i]) / B.target[i]);
    }
    ConvexPolyhedron cell = cd.poly;
    for (Vec3& v : cell.vertices) v = u.centre + u.scale * v;
    const MassProperties mp = mass_properties(cell);
    if (mp.volume < 0) {  // Voro++ face loops the other way round: make them CCW from outside
      for (auto& f : cell.faces) std::reverse(f.begin(), f.end());
    }
    const MassProperties m = mp.volume < 0 ? mass_properties(cell) : mp;
    if (!(m.volume > 0)) continue;  // a numerically empty cell: its round-off goes to the fines
    if (i >= B.n_fragments) continue;  // the lumped fines region: its volume is in parent - fragments
    const double size = sieve_size(cell);
    if (size < st.d_min) {
      out.fines.sizes.push_back(size);
      out.fines.masses.push_back(rq.density * m.volume);
      fines_cells_volume += m.volume;
      continue;
    }
    Fragment fr;
    fr.cell = std::move(cell);
    fr.volume = m.volume;
    fr.mass = rq.density * m.volume;
    fr.centroid = m.centroid;
    fr.inertia = rq.density * m.inertia_per_density;
    fr.sieve_size = size;
    frag_volume += m.volume;
    out.fragments.push_back(std::move(fr));
  }
  // Fines take parent - fragments, so volumes add up to the parent's exactly; the lumped region
  // (and Voro++'s round-off, ~1e-15 of the volume) is what remains after the real fine cells.
  out.fines.volume = out.parent_volume - frag_volume;
  out.fines.mass = rq.density * out.fines.volume;
  const double lumped = out.fines.volume - fines_cells_volume;
  out.fines.lumped_cells = nf;
  if (nf > 0 && lumped > 0) {
    out.fines.lumped_mass = rq.density * lumped;
    const int K = st.fines_classes;
    for (int k = 0; k < K; ++k) {
      out.fines.sizes.push_back(rq.target.size_at(Pf * (k + 0.5) / K));
      out.fines.masses.push_back(out.fines.lumped_mass / K);
    }
  }
  return out;
}

std::vector<ConvexPolyhedron> voronoi_cells(const ConvexPolyhedron& parent, const std::vector<Vec3>& seeds) {
  const UnitParent u = normalise(parent);
  std::vector<Vec3> s;
  s.reserve(seeds.size());
  for (const Vec3& x : seeds) s.push_back((x - u.centre) / u.scale);
  check_seeds(u, s);
  Tessellator tess(u);
  const Tessellation t = tess.run(s, nullptr, true);
  std::vector<ConvexPolyhedron> out(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) {
    if (!(t.cells[i].volume > 0)) continue;
    out[i] = t.cells[i].poly;
    for (Vec3& v : out[i].vertices) v = u.centre + u.scale * v;
    if (mass_properties(out[i]).volume < 0) {
      for (auto& f : out[i].faces) std::reverse(f.begin(), f.end());
    }
  }
  return out;
}

PsdComparison compare_psd(const FragmentResult& r, const SizeDistribution& target, double d_min) {
  PsdComparison c;
  const double L = r.parent_size;
  c.sieves = psd_sieves(L, d_min);
  std::vector<double> sz, ms, fsz, fms;
  for (const Fragment& f : r.fragments) {
    sz.push_back(f.sieve_size);
    ms.push_back(f.mass);
    fsz.push_back(f.sieve_size);
    fms.push_back(f.mass);
  }
  sz.insert(sz.end(), r.fines.sizes.begin(), r.fines.sizes.end());
  ms.insert(ms.end(), r.fines.masses.begin(), r.fines.masses.end());
  c.passing = passing_of(c.sieves, sz, ms);
  c.resolved_passing = passing_of(c.sieves, fsz, fms);
  const double Pd = target.passing(d_min);
  for (size_t k = 0; k < c.sieves.size(); ++k) {
    const double p = target.passing(c.sieves[k]);
    c.target.push_back(p);
    c.resolved_target.push_back(100.0 * std::max(0.0, p - Pd) / (100.0 - Pd));
    c.max_error = std::max(c.max_error, std::abs(c.passing[k] - p));
    c.max_resolved_error = std::max(c.max_resolved_error, std::abs(c.resolved_passing[k] - c.resolved_target[k]));
  }
  c.t10_target = target.passing(0.1 * L);
  c.t10 = passing_of({0.1 * L}, sz, ms)[0];
  return c;
}

}  // namespace breaksim::fragmenter
