#pragma once
/// \file Internal to sim (src/sim and tests/sim): the Bullet-free parts of a contact event, SI
/// units. `Lane::Impl::process_contacts` (lane.cpp) walks Bullet's manifolds into one `Touch`
/// per pair of bodies, measures each new loading with `measure_loading`, decides each body's
/// damage with `decide_damage`, and then replaces the bodies that broke (docs/simulation.md,
/// "Contact events and their energy").
#include <optional>
#include <vector>

#include "core/geometry.hpp"
#include "model/material.hpp"
#include "sim/settings.hpp"

namespace breaksim::sim::detail {

/// The contact points of one pair of bodies at one step, summed (world frame, SI).
struct Touch {
  int a = 0, b = -1;       ///< body ids, a < b; b = -1 is the anvil
  Vec3 p = Vec3::Zero();   ///< sum of the points (unit: m)
  Vec3 n = Vec3::Zero();   ///< sum of the unit normals, each pushing a away from b
  Vec3 pj = Vec3::Zero();  ///< impulse-weighted sum of the points (unit: m x impulse)
  Vec3 nj = Vec3::Zero();  ///< impulse-weighted sum of the normals (unit: impulse)
  double j = 0.0;          ///< total normal impulse (any unit, the same for every point)
  int count = 0;           ///< number of points (unit: count)
  double depth = 0.0;      ///< deepest penetration of the points, Bullet's (unit: m, >= 0)

  /// Adds one point `point` (m) with unit normal `normal` and normal impulse `impulse` (>= 0).
  void add(const Vec3& point, const Vec3& normal, double impulse);
  /// The point of the equivalent single impact (m): the impulse-weighted centre of the points,
  /// their mean when no impulse was applied. It reproduces the solver's momentum and angular
  /// momentum change.
  Vec3 point() const;
  /// The unit normal of the pair (pushes a away from b), weighted like `point`.
  Vec3 normal() const;
};

/// The centre of the contact patch of a new loading (world frame, SI; EventPoint::Patch).
/// `a` and `b` are the world vertices of the two collision hulls (m), `n` the unit normal
/// pushing a away from b, `reach` (m, >= 0) how far along the normal the approach goes within
/// the step. Each body's near set is its vertices within `reach` of its extreme point toward
/// the other (a along -n, b along +n). Projected on the plane normal to n: the area centroid of
/// the overlap of the two near polygons when it has an area, else the mean of the near vertices
/// of one body that lie on the other's near polygon (a vertex or an edge on a face), else
/// `fallback`. The component along n is `fallback`'s (it does not change r x n).
/// `b_is_face`: `b` is one flat face, all of it near (the anvil's top face: over its 0.1 m a
/// normal tilted by 1e-4 rad would put its corners 10 um apart, more than a slow approach's
/// reach). Input it cannot use (no vertices, a NaN reach, a normal that is not unit, a
/// Boost.Geometry exception, a non-finite result) gives `fallback`.
Vec3 patch_centre(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const Vec3& n, double reach, const Vec3& fallback,
                  bool b_is_face = false);

/// One body of a contact pair as the event sees it (SI): its pose (before the step, where
/// Bullet's collision detection found the contact, with EventPoint::Patch; after it with
/// EventPoint::Impulse, the rule before) and its velocities before the step (the approach that
/// made the contact).
struct ContactSide {
  double mass = 0.0;                     ///< (unit: kg), > 0
  Vec3 inertia_diag = Vec3::Ones();      ///< principal moments (unit: kg m^2), > 0
  Mat3 rotation = Mat3::Identity();      ///< principal frame -> world
  Vec3 centroid = Vec3::Zero();          ///< (unit: m)
  Vec3 velocity = Vec3::Zero();          ///< of the centroid, before the step (unit: m/s)
  Vec3 angular_velocity = Vec3::Zero();  ///< before the step (unit: rad/s)
};

/// Inverse effective mass of body `s` along the unit normal `n` at the world point `p` (unit:
/// 1/kg): 1/m + (r x n) . I^-1 . (r x n), r = p - centroid, I in the principal frame.
double inverse_mass_along(const ContactSide& s, const Vec3& p, const Vec3& n);
/// Velocity of body `s` at the world point `p` before the step (unit: m/s): v + w x r.
Vec3 velocity_at(const ContactSide& s, const Vec3& p);

/// Contact stiffness k = Y / (1 - nu^2) (unit: Pa) of a material of Young's modulus `Y` (Pa)
/// and Poisson's ratio `nu`; infinite for Y <= 0 (a rigid body).
double contact_stiffness(double Y, double nu);
/// Share of the event energy that body a of stiffness `k_a` (Pa) takes against body b of
/// stiffness `k_b` (Pa): k_b / (k_a + k_b); 1 when b is rigid (k_b infinite). Dimensionless.
double share_of_a(double k_a, double k_b);
/// The share of body a for a lane: a particle of `mat` against another particle of `mat`
/// (one half), or against the anvil of the settings (`anvil_youngs_modulus`, 0 = rigid: 1).
double share_of_a(const model::Material& mat, const SimSettings& s, bool against_anvil);

/// The measured loading of a new contact (SI).
struct Loading {
  double approach_speed = 0.0;     ///< normal approach speed v_n at the point, > 0 (unit: m/s)
  double inverse_mass = 0.0;       ///< 1/m_eff of the pair along n at the point (unit: 1/kg)
  double energy = 0.0;             ///< event energy by the convention (unit: J)
  double specific_energy_a = 0.0;  ///< share of a / mass of a (unit: J/kg)
  double specific_energy_b = 0.0;  ///< share of b / mass of b (unit: J/kg); 0 against the anvil
};

/// Measures the loading of a new contact between bodies `a` and `b` (`b` null: the anvil, which
/// does not move) at the world point `p` (m) with the unit normal `n` pushing a away from b.
/// Empty when the bodies do not approach each other at `p` (v_n <= 0). The energy is
/// 1/2 v_n^2 / (1/m_eff) (ContactEnergy::EffectiveMass) or 1/2 m_red (v_cm . n)^2 from the
/// centroids' normal approach with the reduced mass (ContactEnergy::CentroidApproach); a takes
/// `share_a` of it (`share_of_a`), b the rest.
std::optional<Loading> measure_loading(const ContactSide& a, const ContactSide* b, const Vec3& p, const Vec3& n,
                                       ContactEnergy convention, double share_a);

/// True when neither share of `l` reaches `min_specific_energy` (J/kg): the event is ignored
/// (no damage, no log entry).
bool below_threshold(const Loading& l, double min_specific_energy);

/// What the damage decision depends on beyond the material (SimSettings' fields of that name).
struct DamageRule {
  double min_specific_energy = 1.0;                             ///< shares below this change nothing (unit: J/kg)
  bool rebreak = true;                                          ///< fragments (generation > 0) may break
  model::E50bReading e50b_reading = model::E50bReading::Exact;  ///< for t10 (eq. 7)
};
/// The rule of a lane's settings.
DamageRule damage_rule(const SimSettings& s);

/// The breakage state of a body before an event.
struct DamageState {
  double E0 = 0.0;          ///< initial fracture energy (unit: J/kg)
  double En = 0.0;          ///< current fracture energy (unit: J/kg)
  double size_class = 0.0;  ///< L of the model (unit: m)
  int generation = 0;       ///< 0 for an original particle
};

/// Damage 1 - E_n/E_0 (dimensionless); 0 when E_0 <= 0.
double damage(double E0, double En);

/// The outcome of an event for one body.
struct DamageDecision {
  bool loaded = false;                             ///< the share reached min_specific_energy: it is absorbed
  double damage_before = 0.0, damage_after = 0.0;  ///< 1 - E_n/E_0 (dimensionless); 1 after a breakage
  bool broke = false;                              ///< the body breaks and is replaced
  double t10 = 0.0;                                ///< model t10 of the breakage (mass %); 0 if it did not break
  double fracture_energy = 0.0;                    ///< E_n after the event (unit: J/kg); unchanged on breakage
};

/// Decides the damage of a body in state `st` taking the specific energy `e` (J/kg) of an event:
/// nothing below `rule.min_specific_energy`; otherwise model::apply_impact (eqs. 4-5): e > E_n
/// breaks it (t10 from eq. 6 at e and its size class) unless it is a fragment and
/// `rule.rebreak` is false (then nothing changes but the absorbed energy), else E_n decreases.
DamageDecision decide_damage(const model::Material& mat, const DamageRule& rule, const DamageState& st, double e);

}  // namespace breaksim::sim::detail
