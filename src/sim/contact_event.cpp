#include "sim/internal/contact_event.hpp"

#include <algorithm>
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
