// Issue 10 (follow-up phase): the step bound by what a body can hit, the narrowphase skipped
// for pairs that cannot touch, progeny collected as spawned, one work queue over specs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>

#include "core/random.hpp"
#include "scene/drop_scene.hpp"
#include "scene/materials.hpp"
#include "sim/drop.hpp"
#include "sim/lane.hpp"

namespace breaksim::sim {
namespace {

// Particles of a drop broken at their first impact.
int broken_count(const DropResult& r) {
  int n = 0;
  for (const auto& p : r.particles) n += p.broken;
  return n;
}

const model::Material& copper() {
  static const model::Material m = scene::load_material("copper_ore");
  return m;
}

InitialBody cube(double edge, const Vec3& centre, const Vec3& v, double fracture_energy = 1e12) {
  InitialBody b;
  b.shape = transformed(make_box(Vec3::Constant(edge / 2)), Mat3::Identity(), centre);
  b.velocity = v;
  b.fracture_energy = fracture_energy;
  return b;
}

// Lowest point of a body's exact cell (unit: m).
double lowest_z(const BodyView& b) {
  double z = INFINITY;
  for (const Vec3& p : b.local_shape.vertices) z = std::min(z, (b.position + b.rotation * p).z());
  return z;
}

TEST(Followup, FreeFragmentFarFromEverythingDoesNotHoldTheStepDown) {
  // A 0.25 mm fragment at 60 m/s, 20 mm above the anvil, moving sideways: the old rule gives
  // it f size / v = 0.01 x 0.25 mm / 60 m/s = 4.2e-8 s; nothing is within reach, so the step
  // is max_free_time_step (free flight), or max_time_step with the free step off.
  {
    SimSettings s;
    s.gravity = 0;
    s.max_free_time_step = s.max_time_step;
    Lane lane(copper(), s, 1);
    lane.add(cube(0.25e-3, Vec3(0, 0, 20e-3), Vec3(60, 0, 0)));
    EXPECT_EQ(lane.step(1.0), s.max_time_step);
  }
  {
    // Spinning at 1e3 rad/s in free flight: it turns at most 2 f = 0.02 rad per step.
    SimSettings s;
    s.gravity = 0;
    Lane lane(copper(), s, 1);
    InitialBody b = cube(0.25e-3, Vec3(0, 0, 20e-3), Vec3(60, 0, 0));
    b.angular_velocity = Vec3(0, 0, 1e3);
    lane.add(b);
    EXPECT_NEAR(lane.step(1.0), 2 * s.max_motion_fraction / 1e3, 1e-12);
  }
  for (StepBound rule : {StepBound::OwnSize, StepBound::Approach}) {
    SimSettings s;
    s.step_bound = rule;
    s.gravity = 0;
    Lane lane(copper(), s, 1);
    lane.add(cube(0.25e-3, Vec3(0, 0, 20e-3), Vec3(60, 0, 0)));
    const double dt = lane.step(1.0);
    if (rule == StepBound::OwnSize) {
      EXPECT_NEAR(dt, 0.01 * 0.25e-3 / 60.0, 1e-12 * dt);
    } else {
      EXPECT_EQ(dt, s.max_free_time_step);
    }
  }
}

TEST(Followup, SlidingOverTheAnvilDoesNotHoldTheStepDown) {
  // anvil_normal_approach: a 0.25 mm fragment 1 um above the anvil at 20 m/s: sliding along the
  // top face only gravity closes its gap, so the anvil allows max_time_step; falling at the same
  // speed, sliding toward the anvil's edge (whose side it could reach), or with the option off
  // (the default), the step is about f size / v.
  const double edge = 0.25e-3, v = 20.0, z = 1e-6 + edge / 2;
  struct Case {
    Vec3 centre, velocity;
    bool free;
  };
  const double half = 0.05;  // the anvil's default half size (unit: m)
  for (const Case& c : {Case{Vec3(0, 0, z), Vec3(v, 0, 0), true}, Case{Vec3(0, 0, z), Vec3(0, 0, -v), false},
                        Case{Vec3(half - 0.2e-3, 0, z), Vec3(v, 0, 0), false}}) {
    for (bool normal : {false, true}) {
      SimSettings s;
      s.anvil_normal_approach = normal;
      Lane lane(copper(), s, 1);
      lane.add(cube(edge, c.centre, c.velocity));
      const double dt = lane.step(1.0);
      if (c.free && normal) {
        EXPECT_EQ(dt, s.max_free_time_step);  // not touching yet: 1 um / (g H) is 2 ms away
      } else {
        EXPECT_LT(dt, 2.0 * s.max_motion_fraction * edge / v);
      }
    }
  }
}

TEST(Followup, PastTheAnvilsEdgeOnlyItsSideCanLimitTheStep) {
  // A 0.25 mm fragment past the anvil's edge and below its top face: the height of its lowest
  // vertex (negative) says nothing about its gap; the gap to the box's side does. 5 mm from
  // the side at 20 m/s it cannot reach the anvil within a free step, whichever way it moves;
  // 0.1 mm (sphere gap) from the side at 20 m/s, it cannot reach it within the cap: the step
  // is the cap. Before the fix the step was about f size / v = 1.25e-7 s in all three cases.
  const double edge = 0.25e-3, v = 20.0, half = 0.05;
  struct Case {
    double x, vx;
    bool free;
  };
  for (const Case& c : {Case{half + 5e-3, v, true}, Case{half + 5e-3, -v, true}, Case{half + 0.2e-3 + edge / 2, -v, false}}) {
    SimSettings s;
    Lane lane(copper(), s, 1);
    lane.add(cube(edge, Vec3(c.x, 0, -1e-3), Vec3(c.vx, 0, 0)));
    const double dt = lane.step(1.0);
    EXPECT_EQ(dt, c.free ? s.max_free_time_step : s.max_time_step) << c.x << " " << c.vx;
  }
}

TEST(Followup, ThrownAtTheAnvilsSideDoesNotTunnel) {
  // A 0.25 mm fragment at 60 m/s into the side of the anvil, 2 mm away and 1 mm below its top
  // face: it is not released to closed-form flight (it would pass through the anvil, as it did
  // before 2026-12-20), the step shrinks as it nears the side, it hits it (an event) and no
  // hull vertex goes deeper into the box than max_motion_fraction x its size (gravity off).
  // Also corner down, its centroid 0.18 mm above the top face (0.72 edges, where the rule for
  // bodies moving up released it) and its lowest corner 0.036 mm below, rising at 0.5 m/s.
  const double edge = 0.25e-3, half = 0.05;
  const Mat3 corner_down = Eigen::Quaterniond::FromTwoVectors(Vec3(1, 1, 1).normalized(), Vec3(0, 0, 1)).toRotationMatrix();
  for (const auto& [z, vz] : {std::pair{-1e-3, 0.0}, std::pair{0.18e-3, 0.5}}) {
    SimSettings s;
    s.gravity = 0;
    Lane lane(copper(), s, 1);
    InitialBody ib = cube(edge, Vec3::Zero(), Vec3(-60, 0, vz));
    ib.shape = transformed(ib.shape, vz > 0 ? corner_down : Mat3::Identity(), Vec3(half + 2e-3 + edge, 0, z));
    lane.add(ib);
    double deepest = 0.0;  // deepest hull vertex inside the anvil's box (m)
    for (int k = 0; k < 100000 && lane.events().empty(); ++k) {
      lane.step(1.0);
      const BodyView b = lane.bodies()[0];
      for (const Vec3& p : b.local_shape.vertices) {
        const Vec3 q = b.position + b.rotation * p;
        deepest = std::max(deepest, std::min({half - std::abs(q.x()), half - std::abs(q.y()), -q.z(), q.z() + 0.5 * half}));
      }
    }
    ASSERT_FALSE(lane.events().empty()) << vz;
    EXPECT_FALSE(lane.bodies()[0].ballistic) << vz;
    EXPECT_LT(deepest, 1.5 * s.max_motion_fraction * edge) << vz;
    EXPECT_EQ(lane.events().front().body_b, -1) << vz;
  }
}

TEST(Followup, ApproachToTheAnvilPenetratesAtMostTheAllowance) {
  // Falling onto the anvil, the step shrinks with the gap (conservative advancement): the
  // hull never goes deeper than max_motion_fraction x size below the anvil top, at 60 m/s
  // for a 0.25 mm fragment and at 10 m/s for a 5 mm particle, flat and tilted.
  for (double edge : {0.25e-3, 5e-3}) {
    for (double tilt : {0.0, 0.5}) {
      SimSettings s;
      Lane lane(copper(), s, 3);
      const double v = edge < 1e-3 ? 60.0 : 10.0;
      InitialBody b = cube(edge, Vec3::Zero(), Vec3(0, 0, -v));
      b.shape = transformed(b.shape, Eigen::AngleAxisd(tilt, Vec3(1, 1, 0).normalized()).toRotationMatrix(), Vec3::Zero());
      double zmin = INFINITY;
      for (const Vec3& p : b.shape.vertices) zmin = std::min(zmin, p.z());
      b.shape = transformed(b.shape, Mat3::Identity(), Vec3(0, 0, 2 * edge - zmin));
      lane.add(b);
      double deepest = INFINITY;
      int steps = 0;
      while (lane.events().empty() && steps < 100000) {
        lane.step(1.0);
        ++steps;
        deepest = std::min(deepest, lowest_z(lane.bodies()[0]));
      }
      ASSERT_FALSE(lane.events().empty());
      const double t_hit = lane.time();
      while (lane.time() < t_hit + 2 * edge / v) {  // time to cross its own size twice
        lane.step(1.0);
        deepest = std::min(deepest, lowest_z(lane.bodies()[0]));
      }
      // Allowance: 1 % of the size; the sieve size of a cube is its edge.
      EXPECT_GE(deepest, -0.01 * edge * (1 + 1e-6)) << "edge " << edge << " tilt " << tilt;
      EXPECT_LT(deepest, 0.0);                                                               // it did reach the anvil
      EXPECT_GT(lane.bodies()[0].velocity.z(), 0.0) << "edge " << edge << " tilt " << tilt;  // and bounced
    }
  }
}

TEST(Followup, BodiesMovingAsOneRigidFieldDoNotLimitEachOther) {
  // Two 0.25 mm cubes in face contact, far above the anvil, with one rigid velocity field
  // (20 m/s and a spin of 2000 rad/s about z): their relative motion is zero, so the step is
  // max_time_step, while the old rule gives f size / (v + w size / 2); no energy is created.
  const double e = 0.25e-3;
  const Vec3 w(0, 0, 2000);
  const Vec3 v0(20, 0, 0);
  for (StepBound rule : {StepBound::OwnSize, StepBound::Approach}) {
    SimSettings s;
    s.step_bound = rule;
    s.gravity = 0;
    Lane lane(copper(), s, 1, AnvilDefinition::none());
    const Vec3 ca(0, -e / 2, 0), cb(0, e / 2, 0);  // field about the origin
    InitialBody a = cube(e, ca, v0 + w.cross(ca)), b = cube(e, cb, v0 + w.cross(cb));
    a.angular_velocity = w;
    b.angular_velocity = w;
    lane.add(a);
    lane.add(b);
    const double e0 = lane.kinetic_energy();
    const double dt = lane.step(1.0);
    double dt_min = dt;
    for (int k = 0; k < 100; ++k) dt_min = std::min(dt_min, lane.step(1.0));
    if (rule == StepBound::Approach) {
      EXPECT_EQ(dt_min, s.max_time_step);
    } else {
      const double vmax = (v0 + w.cross(ca)).norm();
      EXPECT_LT(dt_min, 0.01 * e / vmax);
    }
    EXPECT_LE(lane.kinetic_energy(), e0 * (1 + 1e-9));
  }
}

TEST(Followup, ApproachingPairsStillMeetAtTheClosedFormEnergy) {
  // Two equal cubes head-on at 10 m/s relative, 2 mm apart: the pair limits the step only as
  // they close in, and the event gets v^2/8 each.
  SimSettings s;
  s.gravity = 0;
  Lane lane(copper(), s, 1, AnvilDefinition::none());
  const double a = 5e-3, v = 10.0;
  lane.add(cube(a, Vec3::Zero(), Vec3::Zero()));
  lane.add(cube(a, Vec3(0, 0, a + 2e-3), Vec3(0, 0, -v)));
  const double first = lane.step(1.0);
  EXPECT_EQ(first, s.max_free_time_step);  // 2 mm away: nothing within reach of one step
  // Every free step (longer than the cap) ends at least 2.5 caps of approach before touching.
  auto gap = [&] { return lane.bodies()[1].position.z() - lane.bodies()[0].position.z() - a; };
  EXPECT_GE(gap(), 2.5 * s.max_time_step * v);
  while (lane.events().empty() && lane.time() < 1e-3) {
    const double dt = lane.step(1.0);
    if (dt > s.max_time_step) {
      EXPECT_GE(gap(), 2.5 * s.max_time_step * v * (1 - 1e-9)) << "t = " << lane.time();
    }
  }
  ASSERT_EQ(lane.events().size(), 1u);
  EXPECT_NEAR(lane.events()[0].specific_energy_a, v * v / 8, 1e-6 * v * v);
  EXPECT_NEAR(lane.events()[0].specific_energy_b, v * v / 8, 1e-6 * v * v);
}

DropSpec breaking_scene(int count) {
  scene::DropScene sc = scene::default_drop_scene();
  sc.spec.count = count;
  sc.spec.seed = 7;
  sc.spec.after = 2e-4;
  sc.spec.settings.d_min = 1e-3;  // few fragments: a short test
  scene::ImpactChoice c;
  c.probability = 0.9;
  scene::apply_impact(sc, c, "test");
  return sc.spec;
}

TEST(Followup, SkippingSeparatedPairsChangesNothing) {
  // The separation bound only skips narrowphase calls that could add no contact point: with
  // the old step rule the state is bit-identical with and without it (band skipping off).
  DropSpec spec = breaking_scene(3);
  spec.settings.step_bound = StepBound::OwnSize;
  spec.settings.skip_band_pairs = false;
  spec.settings.skip_separated_pairs = false;
  const DropResult plain = run_drop(spec, 2);
  spec.settings.skip_separated_pairs = true;
  const DropResult skipping = run_drop(spec, 2);
  int broken = 0;
  for (const auto& p : plain.particles) broken += p.broken;
  ASSERT_GT(broken, 0);
  EXPECT_EQ(plain.state_hash, skipping.state_hash);
  EXPECT_EQ(plain.steps, skipping.steps);
  EXPECT_EQ(plain.timing.pairs_skipped, 0u);
  EXPECT_GT(skipping.timing.pairs_skipped, skipping.timing.pairs_processed);
}

TEST(Followup, EverySkippedNarrowphaseCallIsOfHullsApart) {
  // A particle breaks on the anvil at 60 m/s into 0.5 mm fragments that re-break: with and
  // without band skipping, GJK checks every narrowphase call the separation bound skips, and
  // finds the two hulls apart each time (band skipping skips pairs down to a zero gap).
  for (bool band : {false, true}) {
    SimSettings s;
    s.spawn_velocity = SpawnVelocity::PreImpact;
    s.d_min = 0.5e-3;
    s.skip_band_pairs = band;
    Lane lane(scene::load_material("copper_ore"), s, 21);
    InitialBody b;
    b.shape = make_box(Vec3::Constant(1.5e-3));
    for (Vec3& v : b.shape.vertices) v += Vec3(0, 0, 1.5e-3 + 1e-5);
    b.velocity = Vec3(0, 0, -60);
    b.size = 3e-3;
    lane.add(b);
    lane.set_verify_skips(true);
    while (lane.time() < 1e-4) lane.step(1.0);
    EXPECT_GT(lane.broken_count(), 1) << "band " << band;
    EXPECT_GT(lane.timing().skips_verified, 1000u) << "band " << band;
    EXPECT_EQ(lane.timing().skip_violations, 0u) << "band " << band;
  }
}

TEST(Followup, BandSkippingKeepsTheOutcomesWithFewerNarrowphaseCalls) {
  // Band skipping leaves out the narrowphase of pairs proven apart inside Bullet's contact
  // breaking band (points there never reach the solver): far fewer narrowphase calls, as many
  // breakages, the mass exact and no energy created beyond the solver's bound.
  DropSpec spec = breaking_scene(3);
  spec.settings.skip_band_pairs = false;
  const DropResult band_points = run_drop(spec, 2);
  spec.settings.skip_band_pairs = true;
  const DropResult skipping = run_drop(spec, 2);
  ASSERT_GT(broken_count(skipping), 0);
  // two runs that differ: a borderline particle may flip
  EXPECT_LE(std::abs(broken_count(band_points) - broken_count(skipping)), 1);
  EXPECT_LT(3 * skipping.timing.pairs_processed, band_points.timing.pairs_processed);
  EXPECT_LT(skipping.max_mass_error_relative, 1e-12);
  EXPECT_LT(skipping.kinetic_energy_created, 1e-3 * skipping.impact_energy);
}

TEST(Followup, BodiesTurningTogetherKeepTheirGapAlongABodyFrameAxis) {
  // Two 1 mm cubes 5 um apart face to face, launched in one rigid field (turning at 2,000
  // rad/s about the midpoint, no anvil): their relative pose changes only at second order and
  // their gap grows. Kept in the first cube's frame, the separating axis that GJK gave once
  // keeps proving them apart while they turn; in the world frame their turning swings the
  // corners across it within a few steps and GJK is asked again and again. Every skipped
  // narrowphase call is checked by GJK in both cases.
  std::uint64_t probes[2] = {0, 0};
  for (int body_frame = 0; body_frame < 2; ++body_frame) {
    SimSettings s;
    s.body_frame_axes = body_frame == 1;
    s.gravity = 0.0;
    s.max_time_step = 1e-6;
    s.max_free_time_step = s.max_time_step;  // capped steps: 100 of them
    Lane lane(scene::load_material("copper_ore"), s, 5, AnvilDefinition::none());
    const double half = 0.5e-3, gap = 5e-6;
    const Vec3 w(0, 0, 2000);
    for (double side : {-1.0, 1.0}) {
      InitialBody b;
      b.shape = make_box(Vec3::Constant(half));
      const Vec3 c(side * (half + 0.5 * gap), 0, 0);
      for (Vec3& v : b.shape.vertices) v += c;
      b.velocity = w.cross(c);
      b.angular_velocity = w;
      b.fracture_energy = 1e9;  // unbreakable
      lane.add(b);
    }
    lane.set_verify_skips(true);
    while (lane.time() < 1e-4) lane.step(1.0);  // 0.2 rad
    const LaneTiming& t = lane.timing();
    probes[body_frame] = t.pairs_probed + t.step_bound_probes;
    EXPECT_EQ(t.pairs_processed, 0u) << body_frame;          // never touching: every call skipped
    EXPECT_EQ(t.pairs_skipped, lane.steps()) << body_frame;  // one broadphase pair, every step
    EXPECT_EQ(t.skips_verified, t.pairs_skipped) << body_frame;
    EXPECT_EQ(t.skip_violations, 0u) << body_frame;
  }
  EXPECT_EQ(probes[1], 1u);  // the first GJK gave the axis
  EXPECT_GT(probes[0], 10u);
}

TEST(Followup, BodyFrameAxesKeepTheOutcomesWithFewerGjkQueries) {
  // With the separating axes in the first body's frame the breaking scene asks GJK for fewer
  // separation and step bounds, with as many breakages (within one), the mass exact and no
  // energy created beyond the solver's bound.
  DropSpec spec = breaking_scene(3);
  spec.settings.body_frame_axes = false;
  const DropResult world_axes = run_drop(spec, 2);
  spec.settings.body_frame_axes = true;
  const DropResult body_axes = run_drop(spec, 2);
  ASSERT_GT(broken_count(body_axes), 0);
  // two runs that differ: a borderline particle may flip
  EXPECT_LE(std::abs(broken_count(world_axes) - broken_count(body_axes)), 1);
  const auto queries = [](const DropResult& r) { return r.timing.pairs_probed + r.timing.step_bound_probes; };
  std::printf("GJK queries: world-frame axes %llu, body-frame axes %llu\n", static_cast<unsigned long long>(queries(world_axes)),
              static_cast<unsigned long long>(queries(body_axes)));
  EXPECT_LT(queries(body_axes), queries(world_axes));
  EXPECT_LT(body_axes.max_mass_error_relative, 1e-12);
  EXPECT_LT(body_axes.kinetic_energy_created, 1e-3 * body_axes.impact_energy);
}

TEST(Followup, CollectedProgenyIsTheSpawnedProgeny) {
  // Collecting the progeny as spawned (no Bullet bodies) records the same fragments (sizes,
  // masses, positions, velocities) as building them, with the mass ledger exact.
  std::vector<BodyView> views[2];
  double ke[2];
  for (int collect = 0; collect < 2; ++collect) {
    SimSettings s;
    s.d_min = 1e-3;
    Lane lane(copper(), s, 11);
    lane.set_collect_progeny(collect == 1);
    InitialBody b = cube(5e-3, Vec3(0, 0, 2.5e-3 + 1e-5), Vec3(0, 0, -20), 10.0);
    b.size = 5e-3;
    lane.add(b);
    while (lane.broken_count() == 0 && lane.time() < 1e-3) lane.step(1.0);
    ASSERT_EQ(lane.broken_count(), 1);
    views[collect] = lane.bodies();
    ke[collect] = lane.kinetic_energy();
    EXPECT_NEAR(lane.body_mass() + lane.fines_mass(), lane.initial_mass(), 1e-12 * lane.initial_mass());
    EXPECT_EQ(lane.body_count(), static_cast<int>(views[collect].size()));
  }
  ASSERT_EQ(views[0].size(), views[1].size());
  ASSERT_GT(views[0].size(), 3u);
  for (size_t k = 0; k < views[0].size(); ++k) {
    EXPECT_EQ(views[0][k].mass, views[1][k].mass);
    EXPECT_EQ(views[0][k].size, views[1][k].size);
    EXPECT_LT((views[0][k].position - views[1][k].position).norm(), 1e-12);
    EXPECT_LT((views[0][k].velocity - views[1][k].velocity).norm(), 1e-9);
    EXPECT_TRUE(views[1][k].ballistic);
  }
  EXPECT_NEAR(ke[0], ke[1], 1e-9 * ke[0]);
}

TEST(Followup, OneQueueOverSpecsGivesEachSpecsOwnResult) {
  DropSpec a = breaking_scene(2), b = breaking_scene(3);
  b.seed = 8;
  const std::vector<DropResult> both = run_drops({a, b}, 2);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both[0].state_hash, run_drop(a, 1).state_hash);
  EXPECT_EQ(both[1].state_hash, run_drop(b, 2).state_hash);
  EXPECT_EQ(both[1].particles.size(), 3u);
  int calls = 0, last = -1;
  bool monotone = true;
  run_drops({a, b}, 2, [&](int done, int total) {
    ++calls;
    monotone = monotone && done >= last && total == 5;
    last = done;
  });
  EXPECT_TRUE(monotone);
  EXPECT_EQ(last, 5);
  EXPECT_LE(calls, 7);  // once per finished lane (and the first and last report), no polling
}

TEST(Followup, RefinedGapLetsNearlyTouchingPairsTakeLongerSteps) {
  // Two 0.25 mm cubes face to face, 5 um apart (their bounding spheres overlap), one at rest and
  // one sliding past it at 5 m/s: nothing closes the gap. With the spheres only, the pair
  // allows (0 + a) / U = 2.5 um / 5 m/s = 0.5 us; along GJK's separating axis the gap is 5 um,
  // so (5 + 2.5) um / 5 m/s = 1.5 us. Along that axis (axis_closing_rate) the pair does not
  // close at all (no velocity along it, no spin): it allows the 2 us cap. Over 200 steps the
  // hulls never overlap by more than the allowance (they do not overlap at all here: no
  // contact event).
  const double e = 0.25e-3, gap = 5e-6, v = 5.0;
  std::vector<double> first;
  for (const auto& [refine, axis] : {std::pair{false, false}, std::pair{true, false}, std::pair{true, true}}) {
    SimSettings s;
    s.gravity = 0;
    s.max_time_step = 2e-6;  // above the refined step
    s.refine_gaps = refine;
    s.axis_closing_rate = axis;
    Lane lane(copper(), s, 1, AnvilDefinition::none());
    lane.add(cube(e, Vec3(0, 0, 0), Vec3::Zero()));
    lane.add(cube(e, Vec3(0, e + gap, 0), Vec3(v, 0, 0)));
    first.push_back(lane.step(1.0));
    double closest = INFINITY;
    for (int k = 0; k < 200; ++k) {
      lane.step(1.0);
      const std::vector<BodyView> b = lane.bodies();
      if (std::abs(b[1].position.x() - b[0].position.x()) < e)
        closest = std::min(closest, b[1].position.y() - b[0].position.y() - e);
    }
    EXPECT_GT(closest, -0.01 * e) << "refine " << refine << " axis " << axis;
    EXPECT_TRUE(lane.events().empty());
  }
  EXPECT_NEAR(first[0], 0.01 * e / v, 1e-6 * first[0]);
  EXPECT_NEAR(first[1], (gap + 0.01 * e) / v, 1e-3 * first[1]);
  EXPECT_EQ(first[2], 2e-6);
}

// A lane without gravity, with or without the closing rate along an axis, whose falling cube
// of edge `e` meets either the anvil or a resting cube of the same edge just below z = 0.
std::unique_ptr<Lane> over_a_cube_or_the_anvil(bool on_anvil, bool axis, std::uint64_t seed, double e) {
  SimSettings s;
  s.gravity = 0;
  s.axis_closing_rate = axis;
  auto lane = std::make_unique<Lane>(copper(), s, seed, on_anvil ? AnvilDefinition::box(0.05) : AnvilDefinition::none());
  if (!on_anvil) lane->add(cube(e, Vec3(0, 0, -e / 2), Vec3::Zero()));
  return lane;
}

TEST(Followup, SpinAboutTheContactNormalDoesNotCloseTheGap) {
  // A 0.25 mm cube 1 um above another cube (or the anvil), spinning about the vertical at
  // 2e4 rad/s: its lower face turns in its plane, so nothing closes the gap. The full bound
  // counts the spin at the radius, |w| r = 4.3 m/s, and the pair allows about 1 us (the cube's
  // own step, f size over its rim speed, is the floor); along the vertical axis
  // (axis_closing_rate) only the chord's second-order term is left and the pair allows the
  // 2 us cap. Over 300 steps the cube's lowest point keeps its height: no contact, no event.
  const double e = 0.25e-3, gap = 1e-6, w = 2e4;
  for (bool on_anvil : {false, true}) {
    double first[2] = {0, 0};
    for (bool axis : {false, true}) {
      const std::unique_ptr<Lane> owner = over_a_cube_or_the_anvil(on_anvil, axis, 1, e);
      Lane& lane = *owner;
      InitialBody top = cube(e, Vec3(0, 0, gap + e / 2), Vec3::Zero());
      top.angular_velocity = Vec3(0, 0, w);
      const int id = lane.add(top);
      first[axis] = lane.step(1.0);
      double lowest = INFINITY;
      for (int k = 0; k < 300; ++k) {
        lane.step(1.0);
        for (const BodyView& b : lane.bodies()) {
          if (b.id == id) lowest = std::min(lowest, lowest_z(b));
        }
      }
      EXPECT_NEAR(lowest, gap, 1e-9) << "anvil " << on_anvil << " axis " << axis;
      EXPECT_TRUE(lane.events().empty());
    }
    EXPECT_LT(first[0], 0.6 * SimSettings{}.max_time_step) << "anvil " << on_anvil;
    EXPECT_EQ(first[1], SimSettings{}.max_time_step) << "anvil " << on_anvil;
  }
}

TEST(Followup, AxisClosingRateStillStopsATumblingApproach) {
  // A 0.25 mm cube tilted by 0.3 rad, its lowest corner 20 um above another cube (or the
  // anvil), closing at 10 m/s while tumbling at 2e4 rad/s about a horizontal axis, so its
  // corners swing down at up to 4.3 m/s more: across the vertical the spin counts in full (the
  // axis bound is then the full one), and with either bound the hulls overlap by at most the
  // allowance, 1 % of the size, at the step of the first contact.
  const double e = 0.25e-3, v = 10.0, w = 2e4;
  for (bool on_anvil : {false, true}) {
    for (bool axis : {false, true}) {
      const std::unique_ptr<Lane> owner = over_a_cube_or_the_anvil(on_anvil, axis, 2, e);
      Lane& lane = *owner;
      InitialBody top = cube(e, Vec3::Zero(), Vec3(0, 0, -v));
      top.shape = transformed(top.shape, Eigen::AngleAxisd(0.3, Vec3(1, 0, 0)).toRotationMatrix(), Vec3::Zero());
      double zmin = INFINITY;
      for (const Vec3& p : top.shape.vertices) zmin = std::min(zmin, p.z());
      top.shape = transformed(top.shape, Mat3::Identity(), Vec3(0, 0, 20e-6 - zmin));
      top.angular_velocity = Vec3(w, 0, 0);
      const int id = lane.add(top);
      double depth = INFINITY;
      for (int k = 0; k < 100000 && lane.events().empty(); ++k) {
        lane.step(1.0);
        // Below z = 0: into the anvil's top face, or the resting cube's (untouched so far).
        for (const BodyView& x : lane.bodies()) {
          if (x.id == id) depth = lowest_z(x);
        }
      }
      ASSERT_FALSE(lane.events().empty()) << "anvil " << on_anvil << " axis " << axis;
      EXPECT_GE(depth, -0.01 * e * (1 + 1e-6)) << "anvil " << on_anvil << " axis " << axis;
      EXPECT_LT(depth, 0.0) << "anvil " << on_anvil << " axis " << axis;  // it did reach the other
    }
  }
}

TEST(Followup, AWobblingFlatBodyReachesTheAnvilWithinTheAllowance) {
  // A flat 0.5 x 0.5 x 0.2 mm box 5 um above the anvil, spinning at 2e4 rad/s about an axis
  // 0.1 rad off the vertical: torque-free, its spin precesses (unequal inertia), its corners dip
  // and rise, and one of them reaches the anvil. Along the anvil's normal only the spin across
  // it counts, plus the second-order terms of the turn and of the precession: the corner goes
  // no deeper than 1 % of the box's sieve size below the top face before the contact is seen.
  SimSettings s;
  s.gravity = 0;
  Lane lane(copper(), s, 3);
  InitialBody b;
  b.shape = make_box(Vec3(0.25e-3, 0.25e-3, 0.1e-3));
  double zmin = INFINITY;
  for (const Vec3& p : b.shape.vertices) zmin = std::min(zmin, p.z());
  b.shape = transformed(b.shape, Mat3::Identity(), Vec3(0, 0, 5e-6 - zmin));
  b.velocity = Vec3::Zero();
  b.angular_velocity = 2e4 * Vec3(std::sin(0.1), 0, std::cos(0.1));
  b.fracture_energy = 1e12;
  lane.add(b);
  const double sieve = lane.bodies()[0].size;
  double depth = INFINITY;
  for (int k = 0; k < 200000 && lane.events().empty() && lane.bodies_in_contact() == 0 && lane.time() < 2e-3; ++k) {
    lane.step(1.0);
    depth = lowest_z(lane.bodies()[0]);
  }
  ASSERT_GT(lane.bodies_in_contact() + static_cast<int>(lane.events().size()), 0);  // it did reach the anvil
  EXPECT_GE(depth, -0.01 * sieve * (1 + 1e-6));
}

TEST(Followup, LanesMostLikelyToBreakRunFirst) {
  // The fracture energy a lane will draw is known before it runs; run_drops' threads take the
  // lanes in ascending order of it over the impact's specific energy, so a spec at a hundred
  // times the energy comes first, and within a spec the fracture energies ascend.
  const double size = 5e-3;
  for (std::uint64_t seed : {1u, 7u}) {
    SimSettings s;
    Lane lane(copper(), s, seed);
    InitialBody b = cube(size, Vec3(0, 0, 0.01), Vec3::Zero(), -1.0);
    b.size = size;
    lane.add(b);
    EXPECT_EQ(lane.bodies().front().initial_fracture_energy, Lane::first_fracture_energy(copper(), seed, size));
  }
  DropSpec low = breaking_scene(6), high = breaking_scene(6);
  high.impact_velocity = 10 * low.impact_velocity;  // never run: only ordered
  high.seed = low.seed + 1;
  const std::vector<DropSpec> specs{low, high};
  std::vector<LaneJob> jobs;
  for (size_t k = 0; k < specs.size(); ++k)
    for (int i = 0; i < specs[k].count; ++i) jobs.push_back({k, i});
  const std::vector<std::size_t> order = lane_order(specs, jobs);
  ASSERT_EQ(order.size(), jobs.size());
  std::vector<int> seen(jobs.size(), 0);
  for (size_t j : order) seen.at(j) += 1;
  for (int n : seen) EXPECT_EQ(n, 1);  // a permutation
  for (size_t k = 0; k < 6; ++k) EXPECT_EQ(jobs[order[k]].spec, 1u) << k;
  // The seed a lane runs with: run_drop_lane's (derive_seed of the spec's seed and the lane).
  auto e0 = [&](size_t j) {
    const DropSpec& d = specs[jobs[j].spec];
    return Lane::first_fracture_energy(d.material, derive_seed(d.seed, static_cast<std::uint64_t>(jobs[j].lane)), d.size);
  };
  for (size_t k = 1; k < order.size(); ++k)
    if (jobs[order[k]].spec == jobs[order[k - 1]].spec) {
      EXPECT_LE(e0(order[k - 1]), e0(order[k])) << k;
    }
  // The results do not depend on the order: the pinned hashes (Determinism.*) are those of one
  // thread and of two.
}

TEST(Followup, RefinedGapStillStopsAFastApproach) {
  // A 0.25 mm cube at 60 m/s toward a resting one, 20 um away face to face: with the refined gap
  // the step still shrinks as the gap closes, so the faces overlap by at most 1 % of the size
  // and the event has the closed-form energy v^2 / 8 each.
  const double e = 0.25e-3, v = 60.0;
  SimSettings s;
  s.gravity = 0;
  Lane lane(copper(), s, 1, AnvilDefinition::none());
  lane.add(cube(e, Vec3(0, 0, 0), Vec3::Zero()));
  lane.add(cube(e, Vec3(0, e + 20e-6, 0), Vec3(0, -v, 0)));
  double deepest = INFINITY;
  for (int k = 0; k < 20000 && lane.time() < 2e-6; ++k) {
    lane.step(1.0);
    const std::vector<BodyView> b = lane.bodies();
    deepest = std::min(deepest, b[1].position.y() - b[0].position.y() - e);
  }
  ASSERT_FALSE(lane.events().empty());
  EXPECT_GE(deepest, -0.01 * e * (1 + 1e-6));
  EXPECT_NEAR(lane.events()[0].specific_energy_a, v * v / 8, 1e-6 * v * v);
}

TEST(Followup, PairBoundOfASpinningOlderBodyStopsTheApproach) {
  // A 0.5 mm cube spins about the approach axis at 4e4 rad/s (so its faces across that axis stay
  // put) while a newer 2 mm cube, swept first, closes on it face to face at 10 m/s from 2 mm:
  // when the pair's cached bound is read, each side must get its own turned angle (the small
  // body has turned about 8 rad by then; read swapped, the bound came out millimetres too large
  // and the pair no longer limited the step: 2 us steps, 20 um each). The faces overlap by at
  // most 1 % of the smaller size (the spinning cube's own step, 0.5 us, is the floor: 5 um).
  const double ea = 0.5e-3, eb = 2e-3, v = 10.0;
  for (double extra : {0.0, 5e-6, 10e-6, 15e-6}) {  // where the last step lands
    SimSettings s;
    s.gravity = 0;
    Lane lane(copper(), s, 1, AnvilDefinition::none());
    InitialBody small = cube(ea, Vec3(0, 0, 0), Vec3::Zero());
    small.angular_velocity = Vec3(0, 4e4, 0);
    lane.add(small);
    lane.add(cube(eb, Vec3(0, -(ea + eb) / 2 - 2e-3 - extra, 0), Vec3(0, v, 0)));
    double deepest = INFINITY;
    for (int k = 0; k < 100000 && lane.time() < 4e-4 && lane.events().empty(); ++k) {
      lane.step(1.0);
      const std::vector<BodyView> b = lane.bodies();
      deepest = std::min(deepest, b[0].position.y() - b[1].position.y() - (ea + eb) / 2);
    }
    ASSERT_FALSE(lane.events().empty());
    EXPECT_GE(deepest, -0.01 * ea * (1 + 1e-6)) << "start gap 2 mm + " << extra << " m";
  }
}

TEST(Followup, BodiesPastTheAnvilEdgeMovingTogetherAreQuiescent) {
  // Two 0.5 mm cubes 1 mm apart, both at 10 m/s: past the anvil's edge and moving away from it
  // they can only meet each other, at no relative speed, so the lane is quiescent; over the
  // anvil (falling onto it) it is not, and past the edge but approaching each other at 5 m/s
  // (u^2 = 25 J/kg above the 1 J/kg threshold) it is not either.
  const double e = 0.5e-3, half = 0.05;
  struct Case {
    double x;
    Vec3 va, vb;
    bool quiet;
  };
  for (const Case& c :
       {Case{half + 2e-3, Vec3(10, 0, -1), Vec3(10, 0, -1), true}, Case{half - 10e-3, Vec3(10, 0, -1), Vec3(10, 0, -1), false},
        Case{half + 2e-3, Vec3(10, 0, -1), Vec3(10, 5, -1), false}}) {
    SimSettings s;
    Lane lane(copper(), s, 1, AnvilDefinition::box(half));
    lane.add(cube(e, Vec3(c.x, 0, 2e-3), c.va));
    lane.add(cube(e, Vec3(c.x, -1.5e-3, 2e-3), c.vb));
    EXPECT_EQ(lane.quiescent(), c.quiet) << "x " << c.x;
  }
}

}  // namespace
}  // namespace breaksim::sim
