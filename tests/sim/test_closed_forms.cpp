// The simulation against closed forms: free fall, v^2/2 at a face-on impact, restitution,
// v^2/8 head-on, m_eff for an off-centre hit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "model/material.hpp"
#include "scene/materials.hpp"
#include "sim/drop.hpp"
#include "sim/lane.hpp"

namespace breaksim::sim {
namespace {

const model::Material& copper() {
  static const model::Material m = scene::load_material("copper_ore");
  return m;
}

const double kA = 5e-3;  // cube edge (m)

InitialBody cube_at(const Vec3& centre, const Vec3& v, double unbreakable = 1e9) {
  InitialBody b;
  b.shape = transformed(make_box(Vec3::Constant(kA / 2)), Mat3::Identity(), centre);
  b.velocity = v;
  b.fracture_energy = unbreakable;
  return b;
}

TEST(ClosedForms, FreeFall) {
  SimSettings s;
  Lane lane(copper(), s, 1, AnvilDefinition::none());
  lane.add(cube_at(Vec3(0, 0, 0.1), Vec3(0, 0, 0)));
  double t = 0;
  while (t < 0.01 - 1e-15) t += lane.step(0.01 - t);
  const double z = lane.bodies()[0].position.z();
  // Free flight (nothing to meet): steps of max_free_time_step. Semi-implicit Euler: z = z0 -
  // g t^2/2 - g t dt/2 with a fixed dt (an offset of 2.5 um here); the velocity is exact.
  EXPECT_EQ(lane.steps(), static_cast<std::uint64_t>(std::ceil(0.01 / s.max_free_time_step - 1e-9)));
  const double exact = 0.1 - 0.5 * 9.81 * t * t;
  EXPECT_NEAR(z, exact - 0.5 * 9.81 * t * s.max_free_time_step, 1e-3 * 9.81 * t * s.max_free_time_step);
  EXPECT_NEAR(lane.bodies()[0].velocity.z(), -9.81 * t, 1e-9);
}

TEST(ClosedForms, FaceOnDropAbsorbsHalfVSquared) {
  for (double v : {2.0, 10.0, 29.84}) {
    SimSettings s;
    Lane lane(copper(), s, 1);
    lane.add(cube_at(Vec3(0, 0, kA / 2 + 1e-5), Vec3(0, 0, -v)));
    while (lane.events().empty() && lane.time() < 1e-3) lane.step(1.0);
    ASSERT_FALSE(lane.events().empty());
    const ContactEvent& e = lane.events().front();
    // The approach speed includes g over the 10 um gap: v^2 + 2 g h, up to the velocity one
    // step of gravity adds (g dt, dt <= 2 us, the cap): |dE| <= v g dt.
    const double vi2 = v * v + 2 * 9.81 * 1e-5;
    EXPECT_NEAR(e.specific_energy_a, vi2 / 2, 1e-9 * vi2 + v * 9.81 * 2e-6) << "v = " << v;
    EXPECT_EQ(e.body_b, -1);
  }
}

TEST(ClosedForms, CornerImpactEnergyByEffectiveMassAndByCentroid) {
  // A cube (edge a) landing on a corner at horizontal offset r from its centroid: inertia
  // m a^2/6 about any axis, so 1/m_eff = (1/m)(1 + 6 r^2/a^2) and the event gets
  // 1/2 v^2 / (1 + 6 r^2/a^2); the centroid measure gives v^2/2 at any orientation.
  const double v = 10.0;
  const Mat3 R = (Eigen::AngleAxisd(0.6, Vec3(1, 0, 0)) * Eigen::AngleAxisd(0.5, Vec3(0, 1, 0))).toRotationMatrix();
  double e[2];
  double r2 = 0;
  for (int mode = 0; mode < 2; ++mode) {
    SimSettings s;
    s.contact_energy = mode == 0 ? ContactEnergy::EffectiveMass : ContactEnergy::CentroidApproach;
    Lane lane(copper(), s, 1);
    InitialBody b = cube_at(Vec3::Zero(), Vec3(0, 0, -v));
    b.shape = transformed(b.shape, R, Vec3::Zero());
    double zmin = 1e9;
    for (const Vec3& p : b.shape.vertices) zmin = std::min(zmin, p.z());
    b.shape = transformed(b.shape, Mat3::Identity(), Vec3(0, 0, 1e-6 - zmin));
    for (const Vec3& p : b.shape.vertices) {
      if (p.z() < 1e-6 + 1e-12) r2 = (p - mass_properties(b.shape).centroid).head<2>().squaredNorm();
    }
    lane.add(b);
    while (lane.events().empty() && lane.time() < 1e-3) lane.step(1.0);
    ASSERT_FALSE(lane.events().empty());
    e[mode] = lane.events().front().specific_energy_a;
  }
  const double expected = 0.5 * v * v / (1 + 6 * r2 / (kA * kA));
  EXPECT_NEAR(e[0], expected, 1e-3 * expected);
  EXPECT_LT(e[0], 0.9 * 0.5 * v * v);
  EXPECT_NEAR(e[1], 0.5 * v * v, 1e-3 * v * v);
}

TEST(ClosedForms, EventsBelowTheMinimumSpecificEnergyAreIgnored) {
  SimSettings s;
  s.min_specific_energy = 1.0;
  Lane lane(copper(), s, 1);
  lane.add(cube_at(Vec3(0, 0, kA / 2 + 1e-5), Vec3(0, 0, -1.0)));  // 0.5 J/kg
  while (lane.time() < 2e-4) lane.step(1.0);
  EXPECT_TRUE(lane.events().empty());
  EXPECT_EQ(lane.bodies()[0].absorbed_specific_energy, 0.0);
}

TEST(ClosedForms, RestitutionGivesKineticEnergyRatioESquared) {
  for (double e : {0.3, 0.5, 0.8}) {
    SimSettings s;
    s.restitution = e;
    s.gravity = 0;  // isolate the collision
    Lane lane(copper(), s, 1);
    const double v = 5.0;
    lane.add(cube_at(Vec3(0, 0, kA / 2 + 1e-5), Vec3(0, 0, -v)));
    const double ke0 = lane.mechanical_energy();
    while ((lane.events().empty() || lane.bodies_in_contact() > 0) && lane.time() < 2e-3) lane.step(1.0);
    for (int k = 0; k < 20; ++k) lane.step(1.0);
    const double ratio = lane.mechanical_energy() / ke0;
    EXPECT_NEAR(ratio, e * e, 0.01 * e * e) << "e = " << e;
  }
}

TEST(ClosedForms, EqualParticlesHeadOnGetVSquaredOverEight) {
  SimSettings s;
  s.gravity = 0;
  Lane lane(copper(), s, 1, AnvilDefinition::none());
  const double v = 10.0;  // relative approach speed
  lane.add(cube_at(Vec3(0, 0, 0), Vec3(0, 0, 0)));
  lane.add(cube_at(Vec3(0, 0, kA + 1e-5), Vec3(0, 0, -v)));
  while (lane.events().empty() && lane.time() < 1e-3) lane.step(1.0);
  ASSERT_EQ(lane.events().size(), 1u);
  const ContactEvent& ev = lane.events().front();
  EXPECT_NEAR(ev.specific_energy_a, v * v / 8, 1e-6 * v * v);
  EXPECT_NEAR(ev.specific_energy_b, v * v / 8, 1e-6 * v * v);
}

// The first step of a face-on contact may land at any penetration, down to zero: the solver
// then pushes only the points already penetrating, but the event is the whole face's loading.
// Start gaps around one and two steps of the approach (1 and 2 us at 10 m/s), with either cap.
TEST(ClosedForms, FaceOnHeadOnEnergyDoesNotDependOnWhereTheFirstStepLands) {
  const double v = 10.0;
  for (double cap : {1e-6, 2e-6}) {
    for (double gap : {9.95e-6, 9.99e-6, 1e-5, 1.001e-5, 1.98e-5, 2e-5, 3.3e-5}) {
      SimSettings s;
      s.gravity = 0;
      s.max_time_step = cap;
      Lane lane(copper(), s, 1, AnvilDefinition::none());
      lane.add(cube_at(Vec3(0, 0, 0), Vec3(0, 0, 0)));
      lane.add(cube_at(Vec3(0, 0, kA + gap), Vec3(0, 0, -v)));
      while (lane.events().empty() && lane.time() < 1e-3) lane.step(1.0);
      ASSERT_EQ(lane.events().size(), 1u) << "cap " << cap << " gap " << gap;
      const ContactEvent& ev = lane.events().front();
      EXPECT_NEAR(ev.specific_energy_a, v * v / 8, 1e-6 * v * v) << "cap " << cap << " gap " << gap;
      EXPECT_NEAR(ev.specific_energy_b, v * v / 8, 1e-6 * v * v) << "cap " << cap << " gap " << gap;
    }
  }
}

// The rule before (the impulse-weighted point of the first step) is kept as an option; it
// measures the same contact low when the first step lands at zero penetration (the solver's
// first impulse is off-centre), at some start gap with or without band skipping (at 1e-5 m
// without it, at 9.95e-6 m with it: the first manifold is partial either way).
TEST(ClosedForms, ImpulseWeightedEventPointIsLowAtZeroPenetration) {
  const double v = 10.0;
  for (bool band : {false, true}) {
    double lowest = INFINITY;
    for (double gap : {1e-5, 9.95e-6, 2e-5}) {
      SimSettings s;
      s.gravity = 0;
      s.max_time_step = 1e-6;
      s.event_point = EventPoint::Impulse;
      s.skip_band_pairs = band;
      Lane lane(copper(), s, 1, AnvilDefinition::none());
      lane.add(cube_at(Vec3(0, 0, 0), Vec3(0, 0, 0)));
      lane.add(cube_at(Vec3(0, 0, kA + gap), Vec3(0, 0, -v)));
      while (lane.events().empty() && lane.time() < 1e-3) lane.step(1.0);
      ASSERT_EQ(lane.events().size(), 1u);
      lowest = std::min(lowest, lane.events().front().specific_energy_a);
    }
    EXPECT_LT(lowest, 0.9 * v * v / 8) << "band skipping " << band;
  }
}

TEST(ClosedForms, RestingContactIsNotANewEventEveryStep) {
  SimSettings s;
  s.min_specific_energy = 0;  // record even the weakest loadings
  Lane lane(copper(), s, 1);
  lane.add(cube_at(Vec3(0, 0, kA / 2 + 1e-6), Vec3(0, 0, -0.02)));
  unsigned contact_steps = 0;
  while (lane.time() < 10e-3) {
    const bool touching = lane.bodies_in_contact() > 0 && !lane.all_asleep();
    const double dt = lane.step(1.0);
    if (touching) {
      EXPECT_LE(dt, s.max_time_step) << "a step in contact longer than the cap at t = " << lane.time();
    }
    contact_steps += lane.bodies_in_contact() > 0;
  }
  // The landing and its bounces (0.02 m/s halving each time down to the 1 mm/s restitution
  // threshold), not one event per step of resting contact.
  EXPECT_LE(lane.events().size(), 8u);
  EXPECT_GE(lane.events().size(), 1u);
  for (size_t k = 1; k < lane.events().size(); ++k) {
    EXPECT_LT(lane.events()[k].approach_speed, 0.75 * lane.events()[k - 1].approach_speed);
  }
  // Asleep only after rest_time in contact, at most max_time_step per step (free steps only
  // in the flights between bounces and once asleep).
  EXPECT_GE(contact_steps, static_cast<unsigned>(s.rest_time / s.max_time_step));
  EXPECT_TRUE(lane.all_asleep());
  EXPECT_NEAR(lane.bodies()[0].position.z(), kA / 2, 2e-3 * kA);
}

}  // namespace
}  // namespace breaksim::sim
