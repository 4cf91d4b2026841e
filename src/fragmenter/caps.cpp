// The plane cuts of fragment() (internal/caps.hpp).
#include "fragmenter/internal/caps.hpp"

#include <voro++.hh>

#include <algorithm>
#include <cmath>

#include "fragmenter/internal/plan.hpp"

namespace breaksim::fragmenter::detail {
namespace {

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
    scratch.vertices(rc.x(), rc.y(), rc.z(), v);
    scratch.face_vertices(fv);
    polyhedron_from(v, fv, out.poly);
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

}  // namespace

CapCuts cut_caps(const FragmentSetup& s, const ShapeFactors& kf, const FragmenterSettings& st, Rng& rng) {
  const UnitParent& u = s.u;
  const Quantiles& Q = s.quantiles;
  const double q_end = s.q_end;
  CapCuts out;
  out.rest = u.region;
  Region& region = out.rest;
  Vec3& region_inside = out.rest_inside;
  double& q_caps = out.q_taken;
  ConvexPolyhedron rpoly = u.poly;
  while (static_cast<int>(out.pieces.size()) < st.cap_pieces && Q.x(q_caps) >= st.cap_min_size && q_caps < q_end) {
    // The piece's extent on the mass axis: that of a cell of the size at its middle, shortened
    // until the most compact cut of that volume is no coarser than the extent's smallest size,
    // so that every size of the extent can be cut. Then its size is sampled uniformly inside
    // the extent, independently of the extent: the expectation is exact wherever it is cut.
    const double room = q_end - q_caps;
    double D = piece_length(Q, kf, u.volume, q_caps, 0.5, room);
    if (!(D < room * (1 - 1e-9))) break;  // the last piece is the fine level's
    const CapCutter probe(region, rpoly, region_inside, s.impact, 1.0);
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
    out.pieces.push_back(std::move(cd));
    out.plan.push_back({D * u.volume, want});
    out.sizes.push_back(c.size);
    region = c.rest;
    region_inside = c.rest_centroid;
    rpoly = std::move(c.rest_poly);
    q_caps += D;
  }
  return out;
}

}  // namespace breaksim::fragmenter::detail
