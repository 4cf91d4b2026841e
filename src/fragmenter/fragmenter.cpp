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
#include <deque>
#include <future>
#include <map>
#include <mutex>

#include "core/error.hpp"
#include "fragmenter/internal/region.hpp"
#include "core/random.hpp"
#include "core/text.hpp"

namespace breaksim::fragmenter {
using namespace detail;  // the regions, seed checks and quantiles (internal/region.hpp)
namespace {

constexpr double kPi = 3.14159265358979323846;

// The parent normalised to unit sieve size about its centroid: unit = (real - centre) / scale.
struct UnitParent {
  ConvexPolyhedron poly;
  Vec3 centre = Vec3::Zero();
  double scale = 1.0;
  double volume = 0.0;
  Region region;  // the whole parent as a region: its face planes and box
};

// The vertices and face loops of a Voro++ cell whose seed is at (x, y, z).
void polyhedron_of(voro::voronoicell_base& c, double x, double y, double z, std::vector<double>& verts, std::vector<int>& fverts,
                   ConvexPolyhedron& poly) {
  c.vertices(x, y, z, verts);
  c.face_vertices(fverts);
  poly.vertices.resize(verts.size() / 3);
  for (size_t k = 0; k < poly.vertices.size(); ++k) poly.vertices[k] = Vec3(verts[3 * k], verts[3 * k + 1], verts[3 * k + 2]);
  poly.faces.clear();
  for (size_t k = 0; k < fverts.size();) {
    const int m = fverts[k++];
    poly.faces.emplace_back(fverts.begin() + k, fverts.begin() + k + m);
    k += m;
  }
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
  u.region.planes = face_planes(u.poly);
  bounds(u.poly, u.region.lo, u.region.hi);
  u.volume = u.region.volume = mass_properties(u.poly).volume;
  return u;
}

struct CellData {
  double volume = 0.0;       // Voro++ volume, unit coordinates; 0 = empty cell
  std::vector<int> nbr;      // neighbour id per face (>= 0: another cell; < 0: parent face)
  std::vector<double> area;  // area per face
  ConvexPolyhedron poly;     // unit coordinates, filled when extracting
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
  explicit Tessellator(const Region& u) : u_(u) {
    lo_ = u.lo - Vec3::Constant(1e-3);
    hi_ = u.hi + Vec3::Constant(1e-3);
  }

  /// Cell computations of every pass so far (a plain tessellation of n cells counts n).
  long long cells_computed() const { return cells_computed_; }

  Tessellation run(const std::vector<Vec3>& seeds, const std::vector<double>* weights, bool extract) {
    const int n = static_cast<int>(seeds.size());
    cells_computed_ += n;
    Tessellation t;
    t.cells.resize(n);
    if (weights) {
      if (!poly_ || n != poly_n_) {
        int nx, ny, nz;
        grid(n, nx, ny, nz);
        poly_ = std::make_unique<voro::container_poly>(lo_.x(), hi_.x(), lo_.y(), hi_.y(), lo_.z(), hi_.z(), nx, ny, nz, false,
                                                       false, false, 8);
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
      if (extract) polyhedron_of(c_, x, y, z, verts_, fverts_, cd.poly);
    } while (vl.inc());
  }

  const Region& u_;
  Vec3 lo_, hi_;
  std::unique_ptr<voro::container_poly> poly_;
  int poly_n_ = -1;
  long long cells_computed_ = 0;
  voro::voronoicell_neighbor c_;
  std::vector<double> verts_;
  std::vector<int> fverts_;
};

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

// Surface point of the parent along `dir` from the centroid (unit coordinates).
Vec3 surface_point(const UnitParent& u, const Vec3& dir) {
  double t = 1e300;
  for (const Plane& pl : u.region.planes) {
    const double c = pl.n.dot(dir);
    if (c > 1e-12) t = std::min(t, pl.d / c);
  }
  return t * dir;
}

double equivalent_radius(double v) { return std::cbrt(3.0 * v / (4.0 * kPi)); }

struct Layout {
  std::vector<Vec3> seeds;
  std::vector<double> w;       // power weights (unit length^2)
  std::vector<double> target;  // target volumes (unit length^3)
};

// Best-candidate placement: cell i (equivalent radius rho) prefers candidates far from the
// seeds already placed (relative to the radii) and at the distance D from the impact point at
// which its volume rank puts it (small cells near the impact, large far away), weighted by beta.
class Placer {
public:
  Placer(const Region& u, const Vec3& inside_point, const Vec3& impact, double beta, Rng& rng)
      : u_(u), in_(inside_point), q_(impact), beta_(beta), rng_(rng) {}

  /// A seed already placed, of equivalent radius rho.
  void add(const Vec3& x, double rho) {
    pos_.push_back(x);
    rad_.push_back(rho);
  }

  Vec3 place(double rho, double D) {
    Vec3 best = in_;
    double best_score = -1e300;
    const double inset = std::clamp(0.3 * rho, 1e-4, 0.05);
    for (int c = 0; c < 12; ++c) {
      const Vec3 x = sample_inside(u_, rng_, inset, in_);
      double sep = 1.5;
      for (size_t j = 0; j < pos_.size(); ++j) sep = std::min(sep, (x - pos_[j]).norm() / (rho + rad_[j]));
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
  std::vector<Vec3> pos_;
  std::vector<double> rad_;
};

// Seeds for cells of the given target volumes inside the region, largest first. A cell's
// distance from the impact is that of its "shell": the volume of the smaller cells (plus
// `inner_volume`, the volume of a region kept next to the impact) as a half-ball around it.
// `fixed` seeds (with their equivalent radii) are already there and are kept apart from.
Layout make_layout(const Region& region, const Vec3& inside_point, const std::vector<double>& target, double inner_volume,
                   const Vec3& impact, double beta, Rng& rng, const std::vector<std::pair<Vec3, double>>& fixed = {}) {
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

struct FitOptions {
  int max_newton = 0;     // Newton steps
  double rel_tol = 0.05;  // stop when every cell is within rel_tol * V + abs_tol
  double abs_tol = 0.0;   // unit length^3
  double step_face_limit = 2.0;
  double own_cell_margin = 0.8;
};

// Damped Newton on the power weights (semi-discrete optimal transport): dV_i/dw_j = -A_ij/(2 d_ij)
// for neighbours, dV_i/dw_i = sum_j A_ij/(2 d_ij). A step is accepted only if no cell empties and
// the residual drops; otherwise it is halved. Every pass extracts the cells' polyhedra, so the
// accepted one needs no extra pass. `tessellations` counts the passes.
Tessellation fit_weights(Tessellator& tess, Layout& L, const FitOptions& o, int& tessellations, bool warm = false) {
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

// ---- plane cuts (the coarse pieces) ----

// A convex piece cut from a region: its volume and polyhedron (unit coordinates, CCW from outside).
struct CutResult {
  double volume = 0.0;
  ConvexPolyhedron poly;  // unit coordinates, CCW from outside
};

struct Cap {
  ConvexPolyhedron poly;  // the piece: region ∩ {n . x >= h}, unit coordinates
  Region rest;            // region ∩ {n . x <= h}
  ConvexPolyhedron rest_poly;
  Vec3 rest_centroid = Vec3::Zero();
  double size = 0.0;  // sieve size of the piece (unit)
};

// Cuts pieces from a region: a piece of volume V is region ∩ {n . x >= h}; the normal n(phi)
// turns from the region's shortest principal axis (phi = 0: a slab as wide as the region, the
// largest size a piece of that volume can have) toward its longest (phi = pi/2: a cap across
// the length, the most compact), on the side away from the impact. The offset h gives the
// volume exactly (bisection), the angle the size (bisection, the size taken as monotone in it).
struct CapCutter {
  const Region& r;
  const ConvexPolyhedron& rpoly;
  Vec3 rc, a_short, a_long;
  double L_unit;
  Mat3 axes = Mat3::Identity();             // principal axes of the region (columns)
  mutable voro::voronoicell base, scratch;  // the region about rc; a working copy
  bool ok = true;

  CapCutter(const Region& r_, const ConvexPolyhedron& rpoly_, const Vec3& rc_, const Vec3& impact, double L)
      : r(r_), rpoly(rpoly_), rc(rc_), L_unit(L) {
    const PrincipalFrame f = principal_frame(mass_properties(rpoly).inertia_per_density);
    axes = f.axes;
    a_short = f.axes.col(2);
    a_long = f.axes.col(0);
    if (a_short.dot(impact - rc) > 0) a_short = -a_short;
    if (a_long.dot(impact - rc) > 0) a_long = -a_long;
    const Vec3 lo = r.lo - rc - Vec3::Constant(1e-3), hi = r.hi - rc + Vec3::Constant(1e-3);
    base.init(lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z());
    for (const Plane& pl : r.planes) ok = ok && base.plane(pl.n.x(), pl.n.y(), pl.n.z(), 2.0 * (pl.d - pl.n.dot(rc)));
  }
  // The region cut to {m . x <= g}, in `scratch`; false if nothing is left.
  bool cut(const Vec3& m, double g) const {
    scratch = base;
    return scratch.plane(m.x(), m.y(), m.z(), 2.0 * (g - m.dot(rc)));
  }
  double volume(const Vec3& m, double g) const { return cut(m, g) ? scratch.volume() : 0.0; }
  CutResult extract(const Vec3& m, double g) const {
    CutResult out;
    if (!cut(m, g)) return out;
    out.volume = scratch.volume();
    std::vector<double> v;
    std::vector<int> fv;
    polyhedron_of(scratch, rc.x(), rc.y(), rc.z(), v, fv, out.poly);
    if (mass_properties(out.poly).volume < 0) {
      for (auto& f : out.poly.faces) std::reverse(f.begin(), f.end());
    }
    return out;
  }
  // The piece {n.x >= h} of volume V: {(-n).x <= -h}; hv its offset (Illinois regula falsi:
  // the volume is smooth and decreasing in h).
  CutResult piece_along(const Vec3& n, double V, bool extract_poly, double& hv) const {
    double a = 1e300, b = -1e300;
    for (const Vec3& v : rpoly.vertices) {
      a = std::min(a, n.dot(v));
      b = std::max(b, n.dot(v));
    }
    double fa = r.volume - V, fb = -V;  // f(h) = V(h) - V
    int side = 0;
    double h = 0.5 * (a + b);
    for (int it = 0; it < 100; ++it) {
      h = (a * fb - b * fa) / (fb - fa);
      if (!(h > a && h < b)) h = 0.5 * (a + b);
      const double fh = volume(-n, -h) - V;
      if (std::abs(fh) <= 1e-14 * r.volume || b - a <= 1e-14) break;
      if ((fh > 0) == (fa > 0)) {
        a = h;
        fa = fh;
        if (side == -1) fb *= 0.5;
        side = -1;
      } else {
        b = h;
        fb = fh;
        if (side == 1) fa *= 0.5;
        side = 1;
      }
    }
    hv = h;
    if (!extract_poly) return CutResult{};
    return extract(-n, -hv);
  }
  double size_of(const ConvexPolyhedron& p) const { return std::min(sieve_size(p), L_unit); }
  /// The most compact piece's size at volume V (phi = pi/2).
  double min_size(double V) const {
    double h;
    const double phi = 0.5 * kPi;
    return size_of(piece_along(std::cos(phi) * a_short + std::sin(phi) * a_long, V, true, h).poly);
  }
};

Cap cut_piece(const CapCutter& cc, double V, double want, int angle_steps) {
  // The family of cuts turns from a slab across `wide` (phi = 0) to a cap across `compact`
  // (phi = pi/2). By default the slab is across the shortest principal axis on the side away
  // from the impact; when that slab does not reach the planned size, the slab across any of the
  // six principal directions that reaches furthest is taken instead (a tapering side, or a
  // region whose thinnest direction is not where it is widest; the impact may then be in the
  // piece rather than in the rest).
  Vec3 wide = cc.a_short, compact = cc.a_long;
  {
    double h;
    double s_best = cc.size_of(cc.piece_along(wide, V, true, h).poly);
    if (want > s_best * (1 + 1e-3)) {
      for (int k = 0; k < 3; ++k) {
        for (double sign : {1.0, -1.0}) {
          const Vec3 n = sign * cc.axes.col(k);
          if ((n - cc.a_short).norm() < 1e-9) continue;
          const double sn = cc.size_of(cc.piece_along(n, V, true, h).poly);
          if (sn > s_best * (1 + 1e-6)) {
            s_best = sn;
            wide = n;
          }
        }
      }
      if (std::abs(wide.dot(compact)) > 0.5) compact = cc.a_short.cross(wide).norm() > 0.5 ? cc.a_short : cc.axes.col(1);
      compact = (compact - compact.dot(wide) * wide).normalized();
    }
  }
  auto normal = [&](double phi) { return Vec3(std::cos(phi) * wide + std::sin(phi) * compact); };
  auto piece_at = [&](double phi, bool extract, double& hv) { return cc.piece_along(normal(phi), V, extract, hv); };
  auto size_of = [&](const ConvexPolyhedron& p) { return cc.size_of(p); };
  double h0, h1;
  CutResult p0 = piece_at(0.0, true, h0);
  double s0 = size_of(p0.poly), phi = 0.0;
  CutResult best = p0;
  double best_s = s0, best_h = h0;
  if (want < s0) {
    CutResult p1 = piece_at(0.5 * kPi, true, h1);
    const double s1 = size_of(p1.poly);
    if (want <= s1) {
      phi = 0.5 * kPi;
      best = p1;
      best_s = s1;
      best_h = h1;
    } else {
      double a = 0.0, b = 0.5 * kPi;  // s(a) > want > s(b)
      if (!(std::abs(std::log(s0 / want)) < std::abs(std::log(s1 / want)))) {
        best = p1;
        best_s = s1;
        best_h = h1;
        phi = 0.5 * kPi;
      }
      for (int it = 0; it < angle_steps; ++it) {
        const double m = 0.5 * (a + b);
        double hm;
        CutResult pm = piece_at(m, true, hm);
        const double sm = size_of(pm.poly);
        if (std::abs(std::log(sm / want)) < std::abs(std::log(best_s / want))) {
          best = pm;
          best_s = sm;
          best_h = hm;
          phi = m;
        }
        (sm > want ? a : b) = m;
      }
    }
  }
  // The rest is the region on the other side of the chosen plane.
  Cap cap;
  cap.poly = std::move(best.poly);
  cap.size = best_s;
  cap.rest_poly = cc.extract(normal(phi), best_h).poly;
  cap.rest = region_of_cell(cap.rest_poly, cap.rest_centroid);
  return cap;
}

// Length of the piece starting at retained fraction q whose volume is that of a cell of the
// size at `at` (0..1) of its own extent: D V0 = k s^3, s = x(q + at D), at most `room`.
double piece_length(const Quantiles& Q, const ShapeFactors& kf, double V0, double q, double at, double room) {
  auto g = [&](double D) {
    const double s = Q.x(q + at * D);
    return D - kf.at(s) * s * s * s / V0;
  };
  if (g(room) <= 0) return room;
  double lo = 0.0, hi = room;
  for (int it = 0; it < 60 && hi - lo > 1e-9 * room; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

// The walk of plan_fragments over [q_start, q_end) of the mass axis: a piece starting at q gets
// its extent Delta first (the volume of a cell of the size at its middle, or, with
// uniform_in_piece false, at the point where its size is taken), then its size at a uniform
// fraction theta of the extent, s = x(q + theta Delta); the last piece takes what is left.
std::vector<PlannedFragment> plan_pieces(const Quantiles& Q, double q_end, double V0, const ShapeFactors& kf, int max_fragments,
                                         Rng& rng, bool uniform_in_piece, double q_start) {
  std::vector<PlannedFragment> out;
  double q = q_start;
  while (q < q_end * (1 - 1e-12) && static_cast<int>(out.size()) < max_fragments) {
    const double theta = uniform_open01(rng);
    const double room = q_end - q;
    double D = piece_length(Q, kf, V0, q, uniform_in_piece ? 0.5 : theta, room);
    if (static_cast<int>(out.size()) + 1 == max_fragments) D = room;
    out.push_back({D * V0, Q.x(q + theta * D)});
    q += D;
  }
  return out;
}

}  // namespace
double ShapeFactors::at(double s) const {
  if (k.empty()) return 0.4;
  const double x = -std::log2(std::max(s, 1e-300)) / step;
  if (!(x > 0)) return k.front();
  const size_t i = static_cast<size_t>(x);
  if (i + 1 >= k.size()) return k.back();
  const double f = x - static_cast<double>(i);
  return k[i] * (1 - f) + k[i + 1] * f;
}

std::vector<PlannedFragment> plan_fragments(const SizeDistribution& target, double L, double V0, double d_min,
                                            const ShapeFactors& kf, int max_fragments, Rng& rng, bool uniform_in_piece,
                                            double q_start) {
  return plan_pieces(Quantiles(target, L, d_min), 1.0 - target.passing(d_min) / 100.0, V0, kf, max_fragments, rng,
                     uniform_in_piece, q_start);
}

namespace {

std::vector<double> psd_sieves(double L, double d_min) {
  std::vector<double> s = sqrt2_sieve_series(L, d_min);
  if (s.back() > d_min * (1 + 1e-9)) s.push_back(d_min);
  return s;
}

// A point inside the region next to the impact point: the impact pulled toward `centre` (a
// point inside) by about `depth`, further if needed, at least `inset` inside every plane.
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

}  // namespace

namespace {
void validate_settings(const FragmentRequest& rq, const FragmenterSettings& st) {
  // ---- validation: every check before Voro++ is reached ----
  if (!(rq.density > 0) || !std::isfinite(rq.density)) throw InputError("fragmenter: density must be positive");
  if (!(st.d_min > 0) || !std::isfinite(st.d_min)) throw InputError("fragmenter: d_min must be positive");
  if (!(st.impact_refinement >= 0) || !std::isfinite(st.impact_refinement)) {
    throw InputError("fragmenter: impact_refinement must be >= 0");
  }
  if (st.max_cells < 2 || st.max_cells > kMaxCellsHard) {
    throw InputError("fragmenter: max_cells must be in [2, " + std::to_string(kMaxCellsHard) + "]");
  }
  if (!(st.volume_tolerance > 0 && st.volume_tolerance < 1)) throw InputError("fragmenter: volume_tolerance must be in (0, 1)");
  if (!(st.volume_abs_tolerance > 0 && st.volume_abs_tolerance < 1)) {
    throw InputError("fragmenter: volume_abs_tolerance must be in (0, 1)");
  }
  if (!(st.shape_factor > 0.01 && st.shape_factor < 10)) throw InputError("fragmenter: shape_factor must be in (0.01, 10)");
  if (st.calibration_seeds < 1 || st.calibration_seeds > 1000 || st.calibration_rounds < 1 || st.calibration_rounds > 10) {
    throw InputError("fragmenter: calibration_seeds must be in [1, 1000] and calibration_rounds in [1, 10]");
  }
  if (!(st.slab_depth > 0 && st.slab_depth < 1) || !(st.slab_size > 0)) {
    throw InputError("fragmenter: slab_depth must be in (0, 1) and slab_size > 0");
  }
  if (!(st.fine_fit_mass >= 0 && st.fine_fit_mass <= 1)) throw InputError("fragmenter: fine_fit_mass must be in [0, 1]");
  if (st.cap_pieces < 0 || st.cap_pieces > 100 || !(st.cap_min_size >= 0) || st.cap_angle_steps < 0 || st.cap_angle_steps > 30) {
    throw InputError("fragmenter: cap_pieces must be in [0, 100], cap_min_size >= 0, cap_angle_steps in [0, 30]");
  }
  if (st.coarse_size_rounds < 0 || st.coarse_size_rounds > 10)
    throw InputError("fragmenter: coarse_size_rounds must be in [0, 10]");
  if (st.coarse_cells < 0 || st.coarse_newton_iterations < 0 || st.coarse_newton_iterations > 100 ||
      st.fine_newton_iterations < 0 || st.fine_newton_iterations > 100) {
    throw InputError("fragmenter: coarse_cells must be >= 0 and the Newton iterations in [0, 100]");
  }
  if (st.fines_cells < 1 || st.fines_classes < 1 || st.fines_cells > 1000 || st.fines_classes > 1000) {
    throw InputError("fragmenter: fines_cells and fines_classes must be in [1, 1000]");
  }
  if (!(st.own_cell_margin >= 0 && st.own_cell_margin < 1)) throw InputError("fragmenter: own_cell_margin must be in [0, 1)");
  if (!(st.step_face_limit >= 0) || !std::isfinite(st.step_face_limit)) {
    throw InputError("fragmenter: step_face_limit must be >= 0");
  }
}

FragmentResult fragment_with(const FragmentRequest& rq, const FragmenterSettings& st, const ShapeFactors& kf);
}  // namespace

FragmentResult fragment(const FragmentRequest& rq, const FragmenterSettings& st) {
  if (st.learn_shape) {
    validate_settings(rq, st);  // before a calibration runs on these settings
    return fragment_with(rq, st, *learned_shape_factors(rq.parent, st));
  }
  ShapeFactors c;
  c.k = {st.shape_factor};
  return fragment_with(rq, st, c);
}

namespace {
FragmentResult fragment_with(const FragmentRequest& rq, const FragmenterSettings& st, const ShapeFactors& kf) {
  validate_settings(rq, st);
  const UnitParent u = normalise(rq.parent);
  const double Lsize = u.scale;
  if (!(st.d_min < Lsize)) {
    throw InputError("fragmenter: d_min (" + format_number(st.d_min, 6) + " m) must be below the parent size (" +
                     format_number(Lsize, 6) + " m)");
  }
  if (rq.target.passing(Lsize * (1 + 1e-6)) < 100.0 - 1e-9) {
    throw InputError("fragmenter: the target distribution extends above the parent size (" + format_number(Lsize, 6) + " m)");
  }
  Vec3 impact;
  if (rq.impact_point) {
    if (!rq.impact_point->allFinite()) throw InputError("fragmenter: impact point is not finite");
    impact = (*rq.impact_point - u.centre) / u.scale;
    for (const Plane& pl : u.region.planes) {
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

  // ---- plan: fragment volumes and sizes sampled from the target ----
  const double Pf = rq.target.passing(st.d_min);
  const int nf = Pf > 1e-3 ? st.fines_cells : 0;  // below 0.001 % the fines mass is not realised as cells
  const double vf = nf ? Pf / 100.0 * u.volume / nf : 0.0;
  const int max_fragments = std::max(1, st.max_cells - nf);
  Rng rng(rq.seed);
  const FitOptions coarse_fit{st.coarse_newton_iterations, st.volume_tolerance, st.volume_abs_tolerance * u.volume,
                              st.step_face_limit, st.own_cell_margin};
  const FitOptions fine_fit{st.fine_newton_iterations, st.volume_tolerance, st.volume_abs_tolerance * u.volume,
                            st.step_face_limit, st.own_cell_margin};

  struct OutCell {
    const CellData* cell;
    Vec3 seed;
    double target;
    bool fines_cell;
    double planned_size;  // unit
  };
  std::vector<OutCell> cells;
  long long computed = 0;
  int empty = 0;

  Region region = u.region;
  Vec3 region_inside = Vec3::Zero();
  // Coarse pieces as plane cuts from the side away from the impact, each with its planned volume
  // (exact) and its planned size (by the cut's direction), while the plan's sizes are at least
  // `cap_min_size`; the rest region is cut further.
  std::deque<CellData> cap_cells;
  std::vector<PlannedFragment> cap_plan;
  int n_caps = 0;
  double q_caps = 0.0;  // retained mass fraction taken by the plane cuts
  const Quantiles Q(rq.target, Lsize, st.d_min);
  const double q_end = 1.0 - Pf / 100.0;
  {
    ConvexPolyhedron rpoly = u.poly;
    while (n_caps < st.cap_pieces && Q.x(q_caps) >= st.cap_min_size && q_caps < q_end) {
      // The piece's extent on the mass axis: that of a cell of the size at its middle, shortened
      // until the most compact cut of that volume is no coarser than the extent's smallest size,
      // so that every size of the extent can be cut. Then its size is sampled uniformly inside
      // the extent, independently of the extent: the expectation is exact wherever it is cut.
      const double room = q_end - q_caps;
      double D = piece_length(Q, kf, u.volume, q_caps, 0.5, room);
      if (!(D < room * (1 - 1e-9))) break;  // the last piece is the fine level's
      const CapCutter probe(region, rpoly, region_inside, impact, 1.0);
      if (!probe.ok) break;
      bool feasible = false;
      for (int k = 0; k < 10 && !feasible; ++k) {
        feasible = probe.min_size(D * u.volume) <= Q.x(q_caps + D) * (1 + 1e-3);
        if (!feasible) D *= 0.75;
      }
      if (!feasible) break;
      const double theta = uniform_open01(rng);
      const double want = Q.x(q_caps + theta * D);
      Cap c = cut_piece(probe, D * u.volume, want, st.cap_angle_steps);
      if (c.poly.vertices.empty() || !(c.rest.volume > 0)) break;
      CellData cd;
      cd.volume = mass_properties(c.poly).volume;
      cd.poly = std::move(c.poly);
      cap_cells.push_back(std::move(cd));
      cap_plan.push_back({D * u.volume, want});
      region = c.rest;
      region_inside = c.rest_centroid;
      rpoly = std::move(c.rest_poly);
      q_caps += D;
      ++n_caps;
    }
  }
  for (int j = 0; j < n_caps; ++j) {
    // A plane cut has no seed; its centroid stands for it (FragmentResult::seeds).
    cells.push_back({&cap_cells[j], mass_properties(cap_cells[j].poly).centroid, cap_plan[j].volume, false, cap_plan[j].size});
  }
  // The rest of the mass axis, after the plane cuts, planned for the power cells.
  const std::vector<PlannedFragment> plan =
      plan_pieces(Q, q_end, u.volume, kf, std::max(1, max_fragments - n_caps), rng, st.uniform_in_piece, q_caps);
  const int nF = static_cast<int>(plan.size());
  // Two power levels when there are many fragments: the `coarse_cells` largest and one "rest"
  // cell at the impact are fitted first (few cells: cheap passes); the rest cell is then cut
  // into the finer fragments and the fines cells.
  int K = (st.coarse_cells > 0 && nF > st.coarse_cells + st.coarse_cells / 2) ? st.coarse_cells : 0;
  Tessellation T0;
  Layout L0;
  std::unique_ptr<Region> rest_region;
  K = std::min(K, nF - 1);
  if (K > 0) {
    double rest = region.volume;
    std::vector<double> coarse;
    for (int j = 0; j < K; ++j) {
      coarse.push_back(plan[j].volume);
      rest -= plan[j].volume;
    }
    const double rho_rest = equivalent_radius(rest);
    const Vec3 rest_seed = point_near(region, impact, region_inside, 0.7 * rho_rest, 1e-3);
    L0 = make_layout(region, region_inside, coarse, rest, impact, st.impact_refinement, rng, {{rest_seed, rho_rest}});
    // The largest fragment, when planned near the parent's size, is a slab across the parent's
    // shortest axis on the side away from the impact: only a cut across the thinnest direction
    // leaves a piece as wide as the parent in its two larger extents (sieve size ~ L).
    if (n_caps == 0 && st.slab_size < 1 && plan[0].size >= st.slab_size) {
      const PrincipalFrame f = principal_frame(mass_properties(u.poly).inertia_per_density);
      Vec3 a = f.axes.col(2);
      if (a.dot(impact) > 0) a = -a;
      const Vec3 far = surface_point(u, a);
      Vec3 x = st.slab_depth * far;
      if (inside(region, x, 1e-3) && (x - rest_seed).norm() > 1e-3) L0.seeds[0] = x;
    }
    L0.seeds.push_back(rest_seed);
    L0.w.push_back(rho_rest * rho_rest);
    L0.target.push_back(rest);
    check_seeds(region, L0.seeds);
    Tessellator tess0(region);
    T0 = fit_weights(tess0, L0, coarse_fit, out.stats.tessellations);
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
      T0 = fit_weights(tess0, L0, coarse_fit, out.stats.tessellations, /*warm=*/true);
    }
    computed += tess0.cells_computed();
    if (T0.cells[K].volume > 0) {
      for (int j = 0; j < K; ++j) {
        if (T0.cells[j].volume > 0) {
          cells.push_back({&T0.cells[j], L0.seeds[j], plan[j].volume, false, plan[j].size});
        } else ++empty;
      }
      rest_region = std::make_unique<Region>(region_of_cell(T0.cells[K].poly, region_inside));
    }
  }
  const int first_fine = rest_region ? K : 0;
  if (rest_region) region = *rest_region;
  std::vector<double> fine;
  for (int j = first_fine; j < nF; ++j) fine.push_back(plan[j].volume);
  for (int i = 0; i < nf; ++i) fine.push_back(vf);
  {
    const double sum = std::accumulate(fine.begin(), fine.end(), 0.0);
    for (double& v : fine) v *= region.volume / sum;  // the targets fill the region exactly
  }
  Layout L1 = make_layout(region, region_inside, fine, 0.0, impact, st.impact_refinement, rng);
  check_seeds(region, L1.seeds);
  if (static_cast<int>(cells.size() + L1.seeds.size()) > st.max_cells) throw InputError("fragmenter: more cells than max_cells");
  Tessellator tess1(region);
  // A fine level that carries much of the mass (high t10) is fitted like the coarse one: its
  // volume errors no longer average out in the sieve analysis.
  const bool heavy = region.volume > st.fine_fit_mass * u.volume;
  const Tessellation T1 = fit_weights(tess1, L1, heavy ? coarse_fit : fine_fit, out.stats.tessellations);
  computed += tess1.cells_computed();
  const int n_fine_fragments = nF - first_fine;
  for (size_t i = 0; i < L1.seeds.size(); ++i) {
    if (!(T1.cells[i].volume > 0)) {
      ++empty;
      continue;
    }
    const bool fc = static_cast<int>(i) >= n_fine_fragments;
    cells.push_back({&T1.cells[i], L1.seeds[i], L1.target[i], fc, fc ? 0.0 : plan[first_fine + i].size});
  }

  // ---- results in SI ----
  out.stats.cells = static_cast<int>(cells.size()) + empty;
  out.stats.empty_cells = empty;
  out.stats.levels = 1 + (rest_region ? 1 : 0) + (n_caps > 0 ? 1 : 0);
  out.stats.plane_cuts = n_caps;
  out.stats.tessellation_equivalents = static_cast<double>(computed) / std::max(1, out.stats.cells);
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
    fr.planned_size = oc.planned_size * u.scale;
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
    const int K2 = st.fines_classes;
    for (int k = 0; k < K2; ++k) {
      out.fines.sizes.push_back(rq.target.size_at(Pf * (k + 0.5) / K2));
      out.fines.masses.push_back(out.fines.lumped_mass / K2);
    }
  }
  return out;
}

// The reference distribution of the calibration, in relative sizes: a drop-test progeny at
// t10 = 3 % (the Tavares model for copper ore at P0 = 50 %, Table 1), mass % passing s / L.
SizeDistribution reference_target(double L) {
  const std::vector<double> rel = {1.0 / 75, 1.0 / 50, 1.0 / 25, 0.1, 0.25, 0.5, 1.0 / 1.5, 1.0 / 1.2, 1.0};
  const std::vector<double> pass = {0.82, 0.99, 1.57, 3.06, 7.25, 21.8, 31.8, 59.9, 100.0};
  std::vector<double> x;
  for (double r : rel) x.push_back(r * L);
  return SizeDistribution(x, pass);
}

std::string shape_key(const ConvexPolyhedron& parent, const FragmenterSettings& st) {
  FragmenterSettings s = st;
  const UnitParent u = normalise(parent);
  s.d_min = st.d_min / u.scale;  // only d_min / L matters
  std::string key;
  auto put = [&key](const void* p, size_t n) { key.append(static_cast<const char*>(p), n); };
  for (const Vec3& v : u.poly.vertices) put(v.data(), 3 * sizeof(double));
  for (const auto& f : u.poly.faces) {
    const int m = static_cast<int>(f.size());
    put(&m, sizeof m);
    put(f.data(), f.size() * sizeof(int));
  }
  const double fields[] = {s.d_min,           s.impact_refinement, s.shape_factor, s.volume_tolerance, s.volume_abs_tolerance,
                           s.step_face_limit, s.own_cell_margin,   s.slab_size,    s.slab_depth};
  const int ints[] = {s.max_cells,   s.coarse_cells,  s.coarse_newton_iterations, s.coarse_size_rounds, s.fine_newton_iterations,
                      s.fines_cells, s.fines_classes, s.calibration_seeds,        s.calibration_rounds};
  put(fields, sizeof fields);
  put(ints, sizeof ints);
  return key;
}

std::shared_ptr<const ShapeFactors> calibrate(const ConvexPolyhedron& parent, const FragmenterSettings& st) {
  FragmenterSettings s = st;
  s.learn_shape = false;
  const double L = sieve_size(parent);
  const SizeDistribution ref = reference_target(L);
  auto table = std::make_shared<ShapeFactors>();
  const int bins = std::max(1, static_cast<int>(std::ceil(-std::log2(st.d_min / L) / table->step)) + 1);
  table->k.assign(bins, st.shape_factor);
  for (int round = 0; round < st.calibration_rounds; ++round) {
    std::vector<double> sum(bins, 0.0), wsum(bins, 0.0);
    for (int seed = 1; seed <= st.calibration_seeds; ++seed) {
      FragmentRequest rq{parent, 1.0, ref, std::nullopt, static_cast<std::uint64_t>(seed)};
      const FragmentResult r = fragment_with(rq, s, *table);
      for (const Fragment& f : r.fragments) {
        if (!(f.planned_size > 0) || f.sieve_size >= L) continue;  // sizes clamped at L say nothing
        const double b = -std::log2(f.planned_size / L) / table->step;
        const int i = std::clamp(static_cast<int>(std::lround(b)), 0, bins - 1);
        sum[i] += f.volume * std::log(f.sieve_size / f.planned_size);
        wsum[i] += f.volume;
      }
    }
    // A cell that came out larger than planned (log ratio > 0) had more volume than a cell of
    // the planned size needs: the factor drops by exp(-3 ratio). Bins without cells keep theirs.
    for (int i = 0; i < bins; ++i) {
      if (wsum[i] > 0) table->k[i] *= std::exp(-3.0 * sum[i] / wsum[i]);
    }
  }
  return table;
}

}  // namespace

std::shared_ptr<const ShapeFactors> learned_shape_factors(const ConvexPolyhedron& parent, const FragmenterSettings& st) {
  static std::mutex mu;
  static std::map<std::string, std::shared_future<std::shared_ptr<const ShapeFactors>>> cache;
  const std::string key = shape_key(parent, st);
  std::promise<std::shared_ptr<const ShapeFactors>> mine;
  std::shared_future<std::shared_ptr<const ShapeFactors>> fut;
  bool compute = false;
  {
    std::lock_guard<std::mutex> lock(mu);
    auto it = cache.find(key);
    if (it == cache.end()) {
      fut = mine.get_future().share();
      cache.emplace(key, fut);
      compute = true;
    } else {
      fut = it->second;
    }
  }
  if (compute) {
    try {
      mine.set_value(calibrate(parent, st));
    } catch (...) {
      {
        std::lock_guard<std::mutex> lock(mu);
        cache.erase(key);
      }
      mine.set_exception(std::current_exception());
    }
  }
  return fut.get();
}

std::vector<ConvexPolyhedron> voronoi_cells(const ConvexPolyhedron& parent, const std::vector<Vec3>& seeds) {
  const UnitParent u = normalise(parent);
  std::vector<Vec3> s;
  s.reserve(seeds.size());
  for (const Vec3& x : seeds) s.push_back((x - u.centre) / u.scale);
  check_seeds(u.region, s);
  Tessellator tess(u.region);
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

std::vector<double> fine_sieves(double L, double d_min) {
  std::vector<double> s;
  for (int k = 0;; ++k) {
    const double x = L * std::pow(2.0, -k / 8.0);
    if (x < d_min * (1 + 1e-9)) break;
    s.push_back(x);
  }
  for (double n : {1.2, 1.5, 2.0, 4.0, 10.0}) {
    if (L / n > d_min) s.push_back(L / n);
  }
  s.push_back(d_min);
  std::sort(s.begin(), s.end(), std::greater<double>());
  s.erase(std::unique(s.begin(), s.end(), [](double a, double b) { return std::abs(a - b) <= 1e-12 * a; }), s.end());
  return s;
}

PsdComparison compare_psd(const FragmentResult& r, const SizeDistribution& target, double d_min,
                          const std::vector<double>& sieves) {
  PsdComparison c;
  const double L = r.parent_size;
  c.sieves = sieves;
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
    c.resolved_target.push_back(c.sieves[k] < d_min ? 0.0 : 100.0 * std::max(0.0, p - Pd) / (100.0 - Pd));
    c.max_error = std::max(c.max_error, std::abs(c.passing[k] - p));
    c.max_resolved_error = std::max(c.max_resolved_error, std::abs(c.resolved_passing[k] - c.resolved_target[k]));
  }
  c.t10_target = target.passing(0.1 * L);
  c.t10 = passing_of({0.1 * L}, sz, ms)[0];
  return c;
}

PsdComparison compare_psd(const FragmentResult& r, const SizeDistribution& target, double d_min) {
  return compare_psd(r, target, d_min, psd_sieves(r.parent_size, d_min));
}

}  // namespace breaksim::fragmenter
