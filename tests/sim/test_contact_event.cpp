// The pure pieces of a contact event (sim/internal/contact_event.hpp) against closed forms: the
// touch of a pair, the event energy (effective and reduced mass, the stiffness split) and the
// damage decision (threshold, rebreak, the model's equations); and, on a lane, the replacement
// after all events of a step.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "model/material.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "sim/internal/contact_event.hpp"
#include "sim/lane.hpp"

namespace breaksim::sim::detail {
namespace {

const model::Material& copper() {
  static const model::Material m = scene::load_material("copper_ore");
  return m;
}

// A cube of edge a (m) and density rho (kg/m^3) at `centre`, moving at `v`: I = m a^2 / 6.
ContactSide cube(const Vec3& centre, const Vec3& v, double a = 5e-3, double rho = 2930.0) {
  ContactSide s;
  s.mass = rho * a * a * a;
  s.inertia_diag = Vec3::Constant(s.mass * a * a / 6.0);
  s.centroid = centre;
  s.velocity = v;
  return s;
}

const Vec3 kUp(0, 0, 1);  // the anvil's normal: pushes a particle above it away from it

TEST(ContactTouch, ImpulseWeightedPointAndNormal) {
  Touch t;
  const Vec3 p1(0, 0, 0), p2(1e-3, 0, 0);
  const Vec3 n1 = Vec3(0.1, 0, 1).normalized(), n2 = Vec3(-0.1, 0, 1).normalized();
  t.add(p1, n1, 1.0);
  t.add(p2, n2, 3.0);
  EXPECT_EQ(t.count, 2);
  EXPECT_DOUBLE_EQ(t.j, 4.0);
  // (1 p1 + 3 p2) / 4 and the normal of (1 n1 + 3 n2).
  EXPECT_NEAR((t.point() - Vec3(0.75e-3, 0, 0)).norm(), 0.0, 1e-18);
  EXPECT_NEAR((t.normal() - (n1 + 3.0 * n2).normalized()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(t.normal().norm(), 1.0, 1e-15);
}

TEST(ContactTouch, WithoutImpulseThePlainMean) {
  Touch t;
  t.add(Vec3(0, 0, 0), Vec3(0, 0, 1), 0.0);
  t.add(Vec3(2e-3, 0, 0), Vec3(0, 1, 1).normalized(), 0.0);
  EXPECT_NEAR((t.point() - Vec3(1e-3, 0, 0)).norm(), 0.0, 1e-18);
  EXPECT_NEAR((t.normal() - (Vec3(0, 0, 1) + Vec3(0, 1, 1).normalized()).normalized()).norm(), 0.0, 1e-15);
}

// The eight corners of a box of half extents h, rotated by R about its centre c (world, m).
std::vector<Vec3> box_corners(const Vec3& h, const Vec3& c, const Mat3& R = Mat3::Identity()) {
  return transformed(make_box(h), R, c).vertices;
}

TEST(ContactPatch, SlightlyTiltedFaceOnAPlaneIsCentred) {
  // A 5 mm cube tilted by 1e-3 rad (its bottom face 5 um higher at one edge) above a large
  // plate: within a 10 um reach the whole face is the patch, whatever single point the
  // solver pushed; the fallback (a corner) is not used.
  const double a = 5e-3;
  const Mat3 R = Eigen::AngleAxisd(1e-3, Vec3(0, 1, 0)).toRotationMatrix();
  const auto cube_v = box_corners(Vec3::Constant(a / 2), Vec3(0.3e-3, -0.2e-3, a / 2), R);
  const auto plate = box_corners(Vec3(0.1, 0.1, 0.01), Vec3(0, 0, -0.01));
  const Vec3 corner = cube_v[0];
  const Vec3 p = patch_centre(cube_v, plate, kUp, 10e-6, corner);
  EXPECT_NEAR(p.x(), 0.3e-3 - (a / 2) * std::sin(1e-3), 1e-9);  // under the tilted face's centre
  EXPECT_NEAR(p.y(), -0.2e-3, 1e-12);
  EXPECT_DOUBLE_EQ(p.z(), corner.z());  // the normal component is the fallback's
  // With a reach below the tilt only the lower edge (x > centre) is reached: its midpoint.
  const Vec3 e = patch_centre(cube_v, plate, kUp, 1e-6, corner);
  EXPECT_NEAR(e.x(), 0.3e-3 + (a / 2) * std::cos(1e-3) - (a / 2) * std::sin(1e-3), 1e-9);
  EXPECT_NEAR(e.y(), -0.2e-3, 1e-12);
}

TEST(ContactPatch, TheAnvilsTopFaceIsWholeUnderATiltedNormal) {
  // A 0.3 mm fragment lying flat on the 0.1 m anvil, a normal tilted by 1e-4 rad (as Bullet's
  // may be) and a slow approach's reach of 2 um: taken by the reach, the anvil's corners lie up
  // to 10 um apart along the normal and its near set is one corner, so the patch is not found;
  // as a whole face it is, under the fragment's centre.
  const double a = 0.3e-3;
  const auto frag = box_corners(Vec3::Constant(a / 2), Vec3(0.01, -0.004, a / 2));
  std::vector<Vec3> top;
  for (const Vec3& v : box_corners(Vec3(0.05, 0.05, 0.0125), Vec3(0, 0, -0.0125)))
    if (v.z() > -1e-9) top.push_back(v);  // the top face, z = 0
  const Vec3 n = Vec3(1e-4, 0.5e-4, 1).normalized();
  const Vec3 corner = frag[0];
  const Vec3 whole = patch_centre(frag, top, n, 2e-6, corner, true);
  EXPECT_NEAR(whole.x(), 0.01, 1e-8);
  EXPECT_NEAR(whole.y(), -0.004, 1e-8);
  const Vec3 by_reach = patch_centre(frag, top, n, 2e-6, corner, false);
  EXPECT_GT((by_reach - whole).norm(), 0.1 * a);  // what the reach alone would give
}

TEST(ContactPatch, CornerOnAFaceIsTheCorner) {
  const double a = 5e-3;
  const Mat3 R = (Eigen::AngleAxisd(0.6, Vec3(1, 0, 0)) * Eigen::AngleAxisd(0.5, Vec3(0, 1, 0))).toRotationMatrix();
  const auto cube_v = box_corners(Vec3::Constant(a / 2), Vec3(0, 0, 0.01), R);
  Vec3 low = cube_v[0];
  for (const Vec3& v : cube_v)
    if (v.z() < low.z()) low = v;
  const auto plate = box_corners(Vec3(0.1, 0.1, 0.01), Vec3(0, 0, low.z() - 0.01));
  const Vec3 p = patch_centre(cube_v, plate, kUp, 20e-6, Vec3(1, 1, low.z()));
  EXPECT_NEAR((p - low).norm(), 0.0, 1e-12);
}

TEST(ContactPatch, OverlapOfTwoOffsetFacesIsItsCentroid) {
  // Two equal cubes face to face, the upper one shifted by (2, 1) mm: the patch is the
  // overlap, a 3 x 4 mm rectangle centred at (1, 0.5) mm. n pushes a (the upper) up.
  const double a = 5e-3;
  const auto lower = box_corners(Vec3::Constant(a / 2), Vec3(0, 0, -a / 2));
  const auto upper = box_corners(Vec3::Constant(a / 2), Vec3(2e-3, 1e-3, a / 2));
  const Vec3 p = patch_centre(upper, lower, kUp, 1e-6, Vec3(-2e-3, 0, 0));
  EXPECT_NEAR(p.x(), 1e-3, 1e-9);  // Boost.Geometry's centroid: about 1e-8 relative
  EXPECT_NEAR(p.y(), 0.5e-3, 1e-9);
  EXPECT_NEAR(p.z(), 0.0, 1e-18);
}

TEST(ContactPatch, CrossedEdgesFallBackToTheSolversPoint) {
  // An edge of the upper cube (rotated 45 degrees about x) across an edge of the lower one
  // (rotated 45 degrees about y): no area, no vertex on the other's near set.
  const double a = 5e-3;
  const Mat3 Rx = Eigen::AngleAxisd(M_PI / 4, Vec3(1, 0, 0)).toRotationMatrix();
  const Mat3 Ry = Eigen::AngleAxisd(M_PI / 4, Vec3(0, 1, 0)).toRotationMatrix();
  const double r = a / std::sqrt(2.0);
  const auto upper = box_corners(Vec3::Constant(a / 2), Vec3(0, 0, r), Rx);
  const auto lower = box_corners(Vec3::Constant(a / 2), Vec3(0, 0, -r), Ry);
  const Vec3 fallback(1e-6, -2e-6, 0);
  const Vec3 p = patch_centre(upper, lower, kUp, 1e-6, fallback);
  EXPECT_NEAR((p - fallback).norm(), 0.0, 1e-15);
}

TEST(ContactPatch, RandomAndDegenerateInputsGiveAPointOverBodyAOrTheFallback) {
  // Random point clouds (some flattened to a plane, some with repeated points, some tiny),
  // random normals and reaches: the result is finite, keeps the fallback's component along n,
  // and lies over body a's projection (a centroid of the overlap, or vertices of one body lying
  // on the other's near polygon), or is the fallback itself. Bad input gives the fallback.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const double scale = k % 7 == 0 ? 1e-7 : 1e-3;
    const Vec3 n = Vec3(u(rng), u(rng), u(rng) + 2.0).normalized();
    std::vector<Vec3> a, b;
    const int na = 1 + k % 12, nb = 1 + (k / 3) % 12;
    for (int i = 0; i < na; ++i) a.push_back(scale * Vec3(u(rng), u(rng), k % 5 == 0 ? 0.0 : u(rng)));
    for (int i = 0; i < nb; ++i) b.push_back(scale * Vec3(u(rng), u(rng), (k % 5 == 0 ? 0.0 : u(rng)) - 2.0));
    if (k % 11 == 0) b = a;                                  // coincident sets
    if (k % 13 == 0) a.insert(a.end(), a.begin(), a.end());  // repeated points
    const double reach = k % 3 == 0 ? 0.0 : scale * std::abs(u(rng));
    const Vec3 fallback = scale * Vec3(u(rng), u(rng), u(rng));
    const Vec3 p = patch_centre(a, b, n, reach, fallback);
    ASSERT_TRUE(p.allFinite()) << k;
    EXPECT_NEAR(p.dot(n), fallback.dot(n), 1e-9 * scale) << k;
    if ((p - fallback).norm() <= 1e-12 * scale) continue;
    const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    double lo1 = INFINITY, hi1 = -INFINITY, lo2 = INFINITY, hi2 = -INFINITY;
    for (const Vec3& v : a) {
      lo1 = std::min(lo1, v.dot(e1));
      hi1 = std::max(hi1, v.dot(e1));
      lo2 = std::min(lo2, v.dot(e2));
      hi2 = std::max(hi2, v.dot(e2));
    }
    const double tol = 1e-5 * scale;
    EXPECT_GE(p.dot(e1), lo1 - tol) << k;
    EXPECT_LE(p.dot(e1), hi1 + tol) << k;
    EXPECT_GE(p.dot(e2), lo2 - tol) << k;
    EXPECT_LE(p.dot(e2), hi2 + tol) << k;
  }
  const std::vector<Vec3> cube_v = box_corners(Vec3::Constant(1e-3), Vec3(0, 0, 1e-3));
  const std::vector<Vec3> plate = box_corners(Vec3(0.1, 0.1, 0.01), Vec3(0, 0, -0.01));
  const Vec3 fb(1e-4, 0, 0);
  EXPECT_EQ(patch_centre({}, plate, kUp, 1e-6, fb), fb);
  EXPECT_EQ(patch_centre(cube_v, plate, kUp, NAN, fb), fb);
  EXPECT_EQ(patch_centre(cube_v, plate, Vec3(0, 0, 2), 1e-6, fb), fb);  // not a unit normal
  std::vector<Vec3> bad = cube_v;
  bad[3] = Vec3(NAN, 0, 0);
  EXPECT_TRUE(patch_centre(bad, plate, kUp, 1e-6, fb).allFinite());
}

TEST(ContactEnergy, HeadOnOnTheRigidAnvilIsHalfMVSquared) {
  const double v = 4.0, a = 5e-3;
  const ContactSide s = cube(Vec3(0, 0, a / 2), Vec3(0, 0, -v));
  const double share = share_of_a(copper(), SimSettings{}, true);  // anvil_youngs_modulus 0: rigid
  EXPECT_EQ(share, 1.0);
  const auto l = measure_loading(s, nullptr, Vec3(0, 0, 0), kUp, ContactEnergy::EffectiveMass, share);
  ASSERT_TRUE(l.has_value());
  EXPECT_DOUBLE_EQ(l->approach_speed, v);
  EXPECT_DOUBLE_EQ(l->inverse_mass, 1.0 / s.mass);  // centred hit: m_eff = m
  EXPECT_NEAR(l->energy, 0.5 * s.mass * v * v, 1e-12 * s.mass * v * v);
  EXPECT_NEAR(l->specific_energy_a, 0.5 * v * v, 1e-12 * v * v);
  EXPECT_EQ(l->specific_energy_b, 0.0);
}

TEST(ContactEnergy, StiffnessSplit) {
  const model::Material& m = copper();
  EXPECT_DOUBLE_EQ(contact_stiffness(m.youngs_modulus, m.poisson_ratio), m.youngs_modulus / (1 - 0.25 * 0.25));
  EXPECT_TRUE(std::isinf(contact_stiffness(0.0, 0.3)));
  // Two equal materials: half each, particle on particle or on an anvil of the same material.
  EXPECT_DOUBLE_EQ(share_of_a(m, SimSettings{}, false), 0.5);
  SimSettings s;
  s.anvil_youngs_modulus = m.youngs_modulus;
  s.anvil_poisson_ratio = m.poisson_ratio;
  EXPECT_DOUBLE_EQ(share_of_a(m, s, true), 0.5);
  // A stiffer anvil (3 k): the particle takes k_b / (k_a + k_b) = 3/4.
  s.anvil_youngs_modulus = 3.0 * m.youngs_modulus;
  EXPECT_DOUBLE_EQ(share_of_a(m, s, true), 0.75);
  EXPECT_DOUBLE_EQ(share_of_a(2.0, 6.0), 0.75);
  EXPECT_EQ(share_of_a(2.0, INFINITY), 1.0);
}

TEST(ContactEnergy, TwoEqualCubesHeadOnShareHalfOfTheReducedMassEnergy) {
  // Closing at 2 u: m_eff = m/2, E = 1/2 (m/2) (2u)^2 = m u^2, half of it per body: u^2/2 J/kg.
  const double u = 3.0, a = 5e-3;
  const ContactSide A = cube(Vec3(0, 0, a / 2), Vec3(0, 0, -u));
  const ContactSide B = cube(Vec3(0, 0, -a / 2), Vec3(0, 0, u));
  const double share = share_of_a(copper(), SimSettings{}, false);
  const auto l = measure_loading(A, &B, Vec3::Zero(), kUp, ContactEnergy::EffectiveMass, share);
  ASSERT_TRUE(l.has_value());
  EXPECT_DOUBLE_EQ(l->approach_speed, 2 * u);
  EXPECT_NEAR(l->energy, A.mass * u * u, 1e-12 * A.mass * u * u);
  EXPECT_NEAR(l->specific_energy_a, 0.5 * u * u, 1e-12 * u * u);
  EXPECT_NEAR(l->specific_energy_b, 0.5 * u * u, 1e-12 * u * u);
}

TEST(ContactEnergy, ZeroForSeparatingOrSlidingContacts) {
  const double a = 5e-3;
  const ContactSide up = cube(Vec3(0, 0, a / 2), Vec3(0, 0, 2.0));
  EXPECT_FALSE(measure_loading(up, nullptr, Vec3::Zero(), kUp, ContactEnergy::EffectiveMass, 1.0).has_value());
  EXPECT_FALSE(measure_loading(up, nullptr, Vec3::Zero(), kUp, ContactEnergy::CentroidApproach, 1.0).has_value());
  const ContactSide sliding = cube(Vec3(0, 0, a / 2), Vec3(2.0, 0, 0));
  EXPECT_FALSE(measure_loading(sliding, nullptr, Vec3::Zero(), kUp, ContactEnergy::EffectiveMass, 1.0).has_value());
  // Two bodies falling together at the same speed do not approach each other.
  const ContactSide A = cube(Vec3(0, 0, a / 2), Vec3(0, 0, -5.0)), B = cube(Vec3(0, 0, -a / 2), Vec3(0, 0, -5.0));
  EXPECT_FALSE(measure_loading(A, &B, Vec3::Zero(), kUp, ContactEnergy::EffectiveMass, 0.5).has_value());
}

TEST(ContactEnergy, OffCentreHitReducesTheEffectiveMass) {
  // The contact is d off the centroid along world x; the body is turned 90 degrees about z, so
  // r x n = (0, -d, 0) in the world is along the body's x axis: 1/m_eff = 1/m + d^2 / I_1.
  const double v = 4.0, d = 1.5e-3, m = 0.4, I1 = 2e-6, I2 = 5e-6, I3 = 7e-6;
  ContactSide s;
  s.mass = m;
  s.inertia_diag = Vec3(I1, I2, I3);
  s.rotation = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  s.centroid = Vec3(0, 0, 2e-3);
  s.velocity = Vec3(0, 0, -v);
  const Vec3 p(d, 0, 0);
  const double inv = 1.0 / m + d * d / I1;
  EXPECT_NEAR(inverse_mass_along(s, p, kUp), inv, 1e-12 * inv);
  const auto l = measure_loading(s, nullptr, p, kUp, ContactEnergy::EffectiveMass, 1.0);
  ASSERT_TRUE(l.has_value());
  EXPECT_NEAR(l->inverse_mass, inv, 1e-12 * inv);
  EXPECT_NEAR(l->energy, 0.5 * v * v / inv, 1e-12 * v * v / inv);
  EXPECT_LT(l->energy, 0.5 * m * v * v);
  // Without the turn the same offset acts on I_2.
  s.rotation = Mat3::Identity();
  EXPECT_NEAR(inverse_mass_along(s, p, kUp), 1.0 / m + d * d / I2, 1e-12 * inv);
}

TEST(ContactEnergy, SpinAddsToTheApproachAtThePoint) {
  // w = (0, w, 0) at r = (d, 0, -h): w x r = (-w h, 0, -w d): the point moves down by w d more.
  const double v = 2.0, w = 100.0, d = 1e-3, a = 5e-3;
  ContactSide s = cube(Vec3(0, 0, a / 2), Vec3(0, 0, -v));
  s.angular_velocity = Vec3(0, w, 0);
  const Vec3 p(d, 0, 0);
  EXPECT_NEAR((velocity_at(s, p) - Vec3(-w * a / 2, 0, -v - w * d)).norm(), 0.0, 1e-12);
  const auto l = measure_loading(s, nullptr, p, kUp, ContactEnergy::EffectiveMass, 1.0);
  ASSERT_TRUE(l.has_value());
  EXPECT_NEAR(l->approach_speed, v + w * d, 1e-12);
}

TEST(ContactEnergy, CentroidApproachUsesTheReducedMass) {
  // Off-centre and spinning: the centroid measure ignores both, 1/2 m_red (v_cm . n)^2.
  const double v = 4.0, d = 2e-3, a = 5e-3;
  ContactSide A = cube(Vec3(0, 0, a / 2), Vec3(0.5, 0, -v));
  A.angular_velocity = Vec3(0, 30.0, 0);
  const Vec3 p(d, 0, 0);
  const auto anvil = measure_loading(A, nullptr, p, kUp, ContactEnergy::CentroidApproach, 1.0);
  ASSERT_TRUE(anvil.has_value());
  EXPECT_NEAR(anvil->energy, 0.5 * A.mass * v * v, 1e-12 * A.mass * v * v);  // m_red = m on the anvil
  EXPECT_NEAR(anvil->specific_energy_a, 0.5 * v * v, 1e-12 * v * v);
  // The replacement still gets the effective mass at the point.
  EXPECT_NEAR(anvil->inverse_mass, inverse_mass_along(A, p, kUp), 1e-15 * anvil->inverse_mass);
  // Against a body of three times the mass moving up at u: m_red = m M / (m + M).
  const double u = 1.0;
  const ContactSide B = cube(Vec3(0, 0, -a / 2), Vec3(0, 0, u), a, 3 * 2930.0);
  const double m_red = A.mass * B.mass / (A.mass + B.mass);
  const auto pair = measure_loading(A, &B, p, kUp, ContactEnergy::CentroidApproach, 0.5);
  ASSERT_TRUE(pair.has_value());
  const double E = 0.5 * m_red * (v + u) * (v + u);
  EXPECT_NEAR(pair->energy, E, 1e-12 * E);
  EXPECT_NEAR(pair->specific_energy_a, 0.5 * E / A.mass, 1e-12 * E / A.mass);
  EXPECT_NEAR(pair->specific_energy_b, 0.5 * E / B.mass, 1e-12 * E / B.mass);
}

TEST(ContactDamage, EventsBelowTheThresholdAreIgnored) {
  Loading l;
  l.specific_energy_a = 0.4;
  l.specific_energy_b = 0.9;
  EXPECT_TRUE(below_threshold(l, 1.0));
  l.specific_energy_b = 1.0;
  EXPECT_FALSE(below_threshold(l, 1.0));
  // One body's share below the threshold changes nothing for that body.
  const DamageRule rule;  // min_specific_energy 1 J/kg
  const DamageState st{50.0, 40.0, 5e-3, 0};
  const DamageDecision d = decide_damage(copper(), rule, st, 0.99);
  EXPECT_FALSE(d.loaded);
  EXPECT_FALSE(d.broke);
  EXPECT_EQ(d.fracture_energy, 40.0);
  EXPECT_DOUBLE_EQ(d.damage_before, 0.2);
  EXPECT_EQ(d.damage_after, d.damage_before);
  EXPECT_EQ(d.t10, 0.0);
}

TEST(ContactDamage, RuleFromTheSettings) {
  SimSettings s;
  s.min_specific_energy = 2.5;
  s.rebreak = false;
  s.e50b_reading = model::E50bReading::LiteralEq7;
  const DamageRule r = damage_rule(s);
  EXPECT_EQ(r.min_specific_energy, 2.5);
  EXPECT_FALSE(r.rebreak);
  EXPECT_EQ(r.e50b_reading, model::E50bReading::LiteralEq7);
}

TEST(ContactDamage, FollowsTheModelsEquations) {
  const model::Material& m = copper();
  const DamageRule rule;
  const DamageState st{100.0, 80.0, 5e-3, 0};
  // Below E_n: damage by eqs. 4-5, as model::apply_impact gives it.
  const double e = 50.0;
  const model::ImpactOutcome out = model::apply_impact(m.gamma, 80.0, e);
  ASSERT_FALSE(out.broke);
  const DamageDecision d = decide_damage(m, rule, st, e);
  EXPECT_TRUE(d.loaded);
  EXPECT_FALSE(d.broke);
  EXPECT_EQ(d.fracture_energy, out.threshold);
  EXPECT_LT(d.fracture_energy, 80.0);
  EXPECT_NEAR(d.fracture_energy, 80.0 * (1 - out.damage), 1e-12);
  EXPECT_DOUBLE_EQ(d.damage_before, 0.2);
  EXPECT_DOUBLE_EQ(d.damage_after, 1.0 - out.threshold / 100.0);
  EXPECT_EQ(d.t10, 0.0);
  // Above E_n: breakage, t10 from eq. 6 at e and the size class, E_n unchanged.
  const double e_break = 120.0;
  const DamageDecision b = decide_damage(m, rule, st, e_break);
  EXPECT_TRUE(b.loaded);
  EXPECT_TRUE(b.broke);
  EXPECT_EQ(b.damage_after, 1.0);
  EXPECT_EQ(b.fracture_energy, 80.0);
  EXPECT_EQ(b.t10, model::t10(m, 5e-3, e_break, model::E50bReading::Exact));
  EXPECT_GT(b.t10, 0.0);
  // An undamaged record (E0 = 0) reports no damage.
  EXPECT_EQ(damage(0.0, 0.0), 0.0);
}

TEST(ContactDamage, WithoutRebreakAFragmentStaysWhole) {
  const model::Material& m = copper();
  DamageRule rule;
  rule.rebreak = false;
  const DamageState fragment{100.0, 80.0, 2e-3, 1};
  const DamageDecision f = decide_damage(m, rule, fragment, 120.0);
  EXPECT_TRUE(f.loaded);               // the energy is absorbed ...
  EXPECT_FALSE(f.broke);               // ... but the fragment neither breaks ...
  EXPECT_EQ(f.fracture_energy, 80.0);  // ... nor is damaged
  EXPECT_EQ(f.damage_after, f.damage_before);
  EXPECT_EQ(f.t10, 0.0);
  // An original particle still breaks, and a fragment below its threshold is still damaged.
  DamageState original = fragment;
  original.generation = 0;
  EXPECT_TRUE(decide_damage(m, rule, original, 120.0).broke);
  EXPECT_LT(decide_damage(m, rule, fragment, 50.0).fracture_energy, 80.0);
  rule.rebreak = true;
  EXPECT_TRUE(decide_damage(m, rule, fragment, 120.0).broke);
}

// Steps a lane until its first breakage (at most `T`, s); returns the time of that step (s).
double step_to_first_breakage(Lane& lane, double T) {
  double t = 0;
  while (lane.broken_count() == 0 && t < T) t += lane.step(T - t);
  return t;
}

InitialBody weak_cube(const Vec3& centre, const Vec3& v, double fracture_energy) {
  InitialBody b;
  b.shape = transformed(make_box(Vec3::Constant(2.5e-3)), Mat3::Identity(), centre);
  b.velocity = v;
  b.fracture_energy = fracture_energy;
  return b;
}

TEST(ContactReplacement, SeveralBodiesBreakInOneStep) {
  // Five cubes land face-down at once: five events of one step, each breaks its cube.
  SimSettings s;
  s.d_min = 0.5e-3;
  Lane lane(copper(), s, 7, AnvilDefinition::box(0.1, 0));
  for (int i = 0; i < 5; ++i) lane.add(weak_cube(Vec3(i * 8e-3, 0, 2.5e-3 + 1e-5), Vec3(0, 0, -10), 10.0));
  const double t = step_to_first_breakage(lane, 1e-4);
  EXPECT_EQ(lane.broken_count(), 5);
  ASSERT_EQ(lane.events().size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const ContactEvent& e = lane.events()[static_cast<size_t>(i)];
    EXPECT_EQ(e.time, t);
    EXPECT_EQ(e.body_a, i);
    EXPECT_EQ(e.body_b, -1);
    EXPECT_TRUE(e.broke_a);
    EXPECT_NEAR(e.specific_energy_a, 50.0, 1.0);  // v^2/2 face-on
  }
  EXPECT_GT(lane.body_count(), 5);
  EXPECT_LT(lane.max_mass_error(), 1e-12);
}

TEST(ContactReplacement, ABodyThatBrokeTakesPartInNoFurtherEventOfTheStep) {
  // Cube 0 at rest, hit at once by cube 1 from +x and cube 2 from -x (no gravity, no anvil).
  // The pair (0, 1) comes first: both break; the pair (0, 2) is no event, and cube 2 stays.
  SimSettings s;
  s.d_min = 0.5e-3;
  s.gravity = 0;
  Lane lane(copper(), s, 8, AnvilDefinition::none());
  const double gap = 2e-5, a = 5e-3;
  lane.add(weak_cube(Vec3::Zero(), Vec3::Zero(), 5.0));
  lane.add(weak_cube(Vec3(a + gap, 0, 0), Vec3(-8, 0, 0), 5.0));
  lane.add(weak_cube(Vec3(-a - gap, 0, 0), Vec3(8, 0, 0), 5.0));
  step_to_first_breakage(lane, 1e-4);
  ASSERT_EQ(lane.events().size(), 1u);
  const ContactEvent& e = lane.events()[0];
  EXPECT_EQ(e.body_a, 0);
  EXPECT_EQ(e.body_b, 1);
  EXPECT_TRUE(e.broke_a);
  EXPECT_TRUE(e.broke_b);
  EXPECT_EQ(lane.broken_count(), 2);
  bool cube2 = false;
  for (const BodyView& b : lane.bodies()) cube2 = cube2 || b.id == 2;
  EXPECT_TRUE(cube2);
  EXPECT_LT(lane.max_mass_error(), 1e-12);
}

}  // namespace
}  // namespace breaksim::sim::detail
