#include "sim/internal/contact_event.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <cmath>

#include "model/tavares.hpp"

namespace breaksim::sim::detail {

void Touch::add(const Vec3& point, const Vec3& normal, double impulse) {
  p += point;
  n += normal;
  pj += impulse * point;
  nj += impulse * normal;
  j += impulse;
  ++count;
}

Vec3 Touch::point() const { return j > 0 ? Vec3(pj / j) : Vec3(p / count); }

Vec3 Touch::normal() const { return j > 0 ? nj.normalized() : n.normalized(); }

// Boost.Geometry's rescaling policy trips GCC's maybe-uninitialized analysis in its own headers.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace {
namespace bg = boost::geometry;
using P2 = bg::model::d2::point_xy<double>;
using Polygon2 = bg::model::polygon<P2>;

// The near set of `v` along `dir`: the vertices whose height along `dir` is within `reach` of
// the highest, projected on (e1, e2).
std::vector<P2> near_set(const std::vector<Vec3>& v, const Vec3& dir, double reach, const Vec3& e1, const Vec3& e2) {
  double top = -INFINITY;
  for (const Vec3& x : v) top = std::max(top, x.dot(dir));
  std::vector<P2> out;
  for (const Vec3& x : v) {
    if (x.dot(dir) >= top - reach) out.emplace_back(x.dot(e1), x.dot(e2));
  }
  return out;
}

Polygon2 hull_of(const std::vector<P2>& pts) {
  bg::model::multi_point<P2> mp(pts.begin(), pts.end());
  Polygon2 h;
  bg::convex_hull(mp, h);
  return h;
}

Vec3 patch_centre_of(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const Vec3& n, double reach, const Vec3& fallback,
                     bool b_is_face) {
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  const std::vector<P2> na = near_set(a, -n, reach, e1, e2), nb = near_set(b, n, b_is_face ? INFINITY : reach, e1, e2);
  const Polygon2 ha = hull_of(na), hb = hull_of(nb);
  double scale = 0;  // largest squared distance of a projected point from the world origin: the tolerances' scale
  for (const auto* set : {&na, &nb}) {
    for (const P2& q : *set) scale = std::max(scale, q.x() * q.x() + q.y() * q.y());
  }
  const double tiny = 1e-12 * std::max(scale, 1e-300);
  auto lift = [&](double x, double y) -> Vec3 { return x * e1 + y * e2 + fallback.dot(n) * n; };
  if (std::abs(bg::area(ha)) > tiny && std::abs(bg::area(hb)) > tiny) {
    bg::model::multi_polygon<Polygon2> overlap;
    bg::intersection(ha, hb, overlap);
    if (std::abs(bg::area(overlap)) > tiny) {
      P2 c(0.0, 0.0);
      bg::centroid(overlap, c);
      return lift(c.x(), c.y());
    }
  }
  // A vertex or an edge on a face: the near vertices of one body on the other's polygon. The
  // distance allows for rounding (the tolerance of `tiny`, as a length).
  const double eps = 1e-6 * std::sqrt(std::max(scale, 1e-300));
  auto on = [&](const std::vector<P2>& pts, const Polygon2& h, const std::vector<P2>& other) {
    double x = 0, y = 0;
    int k = 0;
    for (const P2& q : pts) {
      const bool inside = other.size() == 1 ? bg::distance(q, other.front()) <= eps : bg::distance(q, h) <= eps;
      if (inside) {
        x += q.x();
        y += q.y();
        ++k;
      }
    }
    return std::make_pair(k, P2(k ? x / k : 0, k ? y / k : 0));
  };
  const auto [ka, ca] = on(na, hb, nb);
  const auto [kb, cb] = on(nb, ha, na);
  // The body with fewer near vertices is the vertex or edge lying on the other's face.
  if (ka > 0 && (kb == 0 || na.size() <= nb.size())) return lift(ca.x(), ca.y());
  if (kb > 0) return lift(cb.x(), cb.y());
  return fallback;
}
}  // namespace

Vec3 patch_centre(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const Vec3& n, double reach, const Vec3& fallback,
                  bool b_is_face) {
  if (a.empty() || b.empty() || !(reach >= 0) || !(std::abs(n.norm() - 1.0) < 1e-6) || !fallback.allFinite()) return fallback;
  try {
    const Vec3 p = patch_centre_of(a, b, n, reach, fallback, b_is_face);
    return p.allFinite() ? p : fallback;
  } catch (const std::exception&) {  // Boost.Geometry refuses input it cannot overlay: the solver's point
    return fallback;
  }
}
#pragma GCC diagnostic pop

double inverse_mass_along(const ContactSide& s, const Vec3& p, const Vec3& n) {
  const Vec3 r = p - s.centroid;
  const Vec3 rn = s.rotation.transpose() * r.cross(n);  // in the principal frame
  return 1.0 / s.mass + rn.cwiseProduct(rn).cwiseQuotient(s.inertia_diag).sum();
}

Vec3 velocity_at(const ContactSide& s, const Vec3& p) { return s.velocity + s.angular_velocity.cross(p - s.centroid); }

double contact_stiffness(double Y, double nu) { return Y > 0 ? Y / (1.0 - nu * nu) : INFINITY; }

double share_of_a(double k_a, double k_b) { return std::isinf(k_b) ? 1.0 : k_b / (k_a + k_b); }

double share_of_a(const model::Material& mat, const SimSettings& s, bool against_anvil) {
  const double kp = contact_stiffness(mat.youngs_modulus, mat.poisson_ratio);
  const double k_other = against_anvil ? contact_stiffness(s.anvil_youngs_modulus, s.anvil_poisson_ratio) : kp;
  return share_of_a(kp, k_other);
}

std::optional<Loading> measure_loading(const ContactSide& a, const ContactSide* b, const Vec3& p, const Vec3& n,
                                       ContactEnergy convention, double share_a) {
  Vec3 vrel = velocity_at(a, p);
  if (b) vrel -= velocity_at(*b, p);
  const double vn = -vrel.dot(n);
  if (!(vn > 0)) return std::nullopt;
  Loading l;
  l.approach_speed = vn;
  l.inverse_mass = inverse_mass_along(a, p, n) + (b ? inverse_mass_along(*b, p, n) : 0.0);
  l.energy = 0.5 * vn * vn / l.inverse_mass;
  if (convention == ContactEnergy::CentroidApproach) {
    Vec3 vcm = a.velocity;
    if (b) vcm -= b->velocity;
    const double vn_cm = std::max(0.0, -vcm.dot(n));
    const double inv_m_red = 1.0 / a.mass + (b ? 1.0 / b->mass : 0.0);
    l.energy = 0.5 * vn_cm * vn_cm / inv_m_red;
  }
  l.specific_energy_a = share_a * l.energy / a.mass;
  l.specific_energy_b = b ? (1.0 - share_a) * l.energy / b->mass : 0.0;
  return l;
}

bool below_threshold(const Loading& l, double min_specific_energy) {
  return std::max(l.specific_energy_a, l.specific_energy_b) < min_specific_energy;
}

DamageRule damage_rule(const SimSettings& s) { return {s.min_specific_energy, s.rebreak, s.e50b_reading}; }

double damage(double E0, double En) { return E0 > 0 ? 1.0 - En / E0 : 0.0; }

DamageDecision decide_damage(const model::Material& mat, const DamageRule& rule, const DamageState& st, double e) {
  DamageDecision d;
  d.damage_before = damage(st.E0, st.En);
  d.damage_after = d.damage_before;
  d.fracture_energy = st.En;
  if (e < rule.min_specific_energy) return d;
  d.loaded = true;
  const bool may_break = rule.rebreak || st.generation == 0;
  const model::ImpactOutcome out = model::apply_impact(mat.gamma, st.En, e);
  if (out.broke && may_break) {
    d.broke = true;
    d.damage_after = 1.0;
    d.t10 = model::t10(mat, st.size_class, e, rule.e50b_reading);
  } else if (!out.broke) {
    d.fracture_energy = out.threshold;
    d.damage_after = damage(st.E0, out.threshold);
  }
  return d;
}

}  // namespace breaksim::sim::detail
