// The set-up of one fragmentation (internal/setup.hpp): the first seam of fragment().
#include "fragmenter/internal/setup.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/text.hpp"

namespace breaksim::fragmenter::detail {
namespace {

void check_parent(const ConvexPolyhedron& p) {
  const std::string why = check_convex_polyhedron(p, 1e-9);
  if (!why.empty()) throw InputError("fragmenter: invalid parent polyhedron: " + why);
}

}  // namespace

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

Vec3 surface_point(const UnitParent& u, const Vec3& dir) {
  double t = 1e300;
  for (const Plane& pl : u.region.planes) {
    const double c = pl.n.dot(dir);
    if (c > 1e-12) t = std::min(t, pl.d / c);
  }
  return t * dir;
}

FragmentSetup set_up(const FragmentRequest& rq, const FragmenterSettings& st) {
  UnitParent u = normalise(rq.parent);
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
  const MassProperties parent_mp = mass_properties(rq.parent);
  // The plan's share of the target: the mass below d_min is lumped into fines cells near the
  // impact (below 0.001 % it is not realised as cells), the rest is planned as fragments.
  const double Pf = rq.target.passing(st.d_min);
  const int nf = Pf > 1e-3 ? st.fines_cells : 0;
  const double vf = nf ? Pf / 100.0 * u.volume / nf : 0.0;
  const int max_fragments = std::max(1, st.max_cells - nf);
  const double q_end = 1.0 - Pf / 100.0;
  Quantiles Q(rq.target, Lsize, st.d_min);
  return FragmentSetup{std::move(u),  impact, parent_mp.volume, rq.density * parent_mp.volume, Pf, nf, vf,
                       max_fragments, q_end,  std::move(Q)};
}

}  // namespace breaksim::fragmenter::detail
