// Hard cases of the simulation: fast tiny fragments, spawning in face contact, slivers, piles at
// rest, extreme mass ratios, re-breakage with the mass ledger, repeated sub-critical impacts,
// determinism across thread counts.
#include <gtest/gtest.h>

#include <cmath>

#include "model/tavares.hpp"
#include "scene/drop_scene.hpp"
#include "scene/materials.hpp"
#include "sim/drop.hpp"
#include "sim/lane.hpp"

namespace breaksim::sim {
namespace {

const model::Material& copper() {
  static const model::Material m = scene::load_material("copper_ore");
  return m;
}

InitialBody box_body(const Vec3& half, const Vec3& centre, const Vec3& v, double fracture_energy) {
  InitialBody b;
  b.shape = transformed(make_box(half), Mat3::Identity(), centre);
  b.velocity = v;
  b.fracture_energy = fracture_energy;
  return b;
}

bool finite(const BodyView& b) { return b.position.allFinite() && b.velocity.allFinite() && b.angular_velocity.allFinite(); }

TEST(HardCases, TinyFragmentAt60MetresPerSecondDoesNotTunnel) {
  SimSettings s;
  for (double tilt : {0.0, 0.4}) {
    Lane lane(copper(), s, 3);
    InitialBody b = box_body(Vec3::Constant(0.125e-3), Vec3::Zero(), Vec3(0, 0, -60), 1e12);
    b.shape = transformed(b.shape, Eigen::AngleAxisd(tilt, Vec3(1, 1, 0).normalized()).toRotationMatrix(), Vec3(0, 0, 0.5e-3));
    lane.add(b);
    while (lane.time() < 2e-4) lane.step(1.0);
    ASSERT_FALSE(lane.events().empty());
    const BodyView v = lane.bodies()[0];
    EXPECT_TRUE(finite(v));
    EXPECT_GT(v.position.z(), 0.0) << "tilt " << tilt;  // still above the anvil top
    EXPECT_GT(v.velocity.z(), 0.0);                     // it bounced
  }
}

// Bodies in contact keep the cap even when no bound on their closing rate would hold them:
// two cubes at rest, face to face, without gravity (U = 0); at rest they fall asleep only after
// rest_time in capped steps. Not in contact, the same pair 1 mm apart takes the free step.
TEST(HardCases, BodiesAtRestInContactKeepTheCap) {
  for (double gap : {0.0, 1e-3}) {
    SimSettings s;
    s.gravity = 0;
    Lane lane(copper(), s, 11, AnvilDefinition::none());
    lane.add(box_body(Vec3::Constant(2.5e-3), Vec3::Zero(), Vec3::Zero(), 1e9));
    lane.add(box_body(Vec3::Constant(2.5e-3), Vec3(0, 0, 5e-3 + gap), Vec3::Zero(), 1e9));
    lane.step(1.0);  // the contact is found in this step
    if (gap == 0) {
      ASSERT_GT(lane.bodies_in_contact(), 0);
      for (int k = 0; k < 5; ++k) EXPECT_EQ(lane.step(1.0), s.max_time_step) << "step " << k;
    } else {
      EXPECT_EQ(lane.step(1.0), s.max_free_time_step);
    }
  }
}

// A particle that breaks on its first contact: its fragments are spawned in face contact.
TEST(HardCases, SpawnedSiblingsCreateNoEnergy) {
  for (SpawnVelocity mode : {SpawnVelocity::PostLoading, SpawnVelocity::PreImpact}) {
    SimSettings s;
    s.spawn_velocity = mode;
    Lane lane(copper(), s, 11);
    InitialBody b = box_body(Vec3::Constant(2.5e-3), Vec3(0, 0, 2.5e-3 + 1e-5), Vec3(0, 0, -20), 10.0);
    b.shape = transformed(b.shape, Eigen::AngleAxisd(0.3, Vec3(1, 0, 0)).toRotationMatrix(), Vec3(0, 0, 1.5e-3));
    b.size = 5e-3;
    lane.add(b);
    const double e0 = lane.mechanical_energy();
    while (lane.broken_count() == 0 && lane.time() < 1e-3) lane.step(1.0);
    ASSERT_EQ(lane.broken_count(), 1);
    EXPECT_GT(lane.bodies().size(), 5u);
    EXPECT_LE(lane.replacement_energy_created(), 1e-12 * e0);
    // Just after spawning, the siblings in face contact gain nothing: their mechanical energy
    // rises at most by lifting them out of the parent's last penetration into the anvil (at
    // most one step's motion, 1 % of the 5 mm size: M g 0.05 mm, 1e-7 of the impact energy).
    const double e_spawn = lane.mechanical_energy();
    const double lift = lane.body_mass() * 9.81 * 0.01 * 5e-3;
    for (int k = 0; k < 10; ++k) {
      lane.step(1.0);
      EXPECT_LE(lane.mechanical_energy(), e_spawn + lift) << "step " << k;
    }
    for (int k = 0; k < 300; ++k) lane.step(1.0);
    // Over the following 300 steps (impacts of the fragments on the anvil, re-breakage in
    // PreImpact mode) the solver's positive energy errors stay below 0.1 % (PostLoading) and
    // 1 % (PreImpact) of the impact energy.
    const double bound = mode == SpawnVelocity::PostLoading ? 1e-3 : 1e-2;
    EXPECT_LT(lane.energy_created(), bound * e0) << "mode " << static_cast<int>(mode);
    EXPECT_LE(lane.mechanical_energy(), e0);
  }
}

TEST(HardCases, SliverRestsStably) {
  SimSettings s;
  Lane lane(copper(), s, 5);
  // Aspect ratio 25: 0.1 x 0.1 x 2.5 mm, lying on the anvil.
  lane.add(box_body(Vec3(1.25e-3, 0.05e-3, 0.05e-3), Vec3(0, 0, 0.05e-3 + 1e-7), Vec3(0, 0, -0.01), 1e12));
  const double e0 = lane.mechanical_energy();
  while (lane.time() < 0.02) lane.step(1.0);
  const BodyView v = lane.bodies()[0];
  EXPECT_TRUE(finite(v));
  EXPECT_NEAR(v.position.z(), 0.05e-3, 2e-6);
  EXPECT_LE(lane.mechanical_energy(), e0);
  EXPECT_TRUE(lane.all_asleep());
}

TEST(HardCases, PileAtRestGainsNoEnergyInOneSecond) {
  SimSettings s;
  Lane lane(copper(), s, 9);
  // A 3-layer pile of 1 mm cubes.
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i)
      lane.add(box_body(Vec3::Constant(0.5e-3), Vec3(1.05e-3 * (i - 1), 0.3e-3 * k, 0.5e-3 + 1.001e-3 * k + 1e-7), Vec3::Zero(),
                        1e12));
  while (lane.time() < 0.01) lane.step(1.0);  // settle
  const double e_settled = lane.mechanical_energy();
  const double created_before = lane.energy_created();
  while (lane.time() < 1.01) lane.step(1.0);
  for (const BodyView& b : lane.bodies()) EXPECT_TRUE(finite(b));
  EXPECT_LE(lane.mechanical_energy(), e_settled + 1e-12);
  // Weight of the pile times 1 nm: the bound on any energy the resting contacts may inject.
  EXPECT_LT(lane.energy_created() - created_before, 9 * 2.93e-6 * 9.81 * 1e-9);
  EXPECT_TRUE(lane.all_asleep());
}

TEST(HardCases, FragmentOnAnAnvilAMillionTimesHeavier) {
  SimSettings s;
  s.gravity = 0;
  const double m = 2930 * 1e-9;                                    // a 1 mm cube of ore
  Lane lane(copper(), s, 2, AnvilDefinition::box(0.01, 1e6 * m));  // free, a million times heavier
  lane.add(box_body(Vec3::Constant(0.5e-3), Vec3(0, 0, 0.5e-3 + 1e-6), Vec3(0, 0, -10), 1e12));
  const double e0 = lane.mechanical_energy();
  while (lane.time() < 2e-4) lane.step(1.0);
  const BodyView v = lane.bodies()[0];
  EXPECT_TRUE(finite(v));
  EXPECT_GT(v.velocity.z(), 0);
  EXPECT_LE(lane.mechanical_energy(), e0 * (1 + 1e-9));  // the heavy anvil's share is below 1e-6
  EXPECT_GT(v.position.z(), 0.4e-3);
}

TEST(HardCases, RebreakingAt60MetresPerSecondKeepsTheLedgerExact) {
  SimSettings s;
  s.spawn_velocity = SpawnVelocity::PreImpact;  // fragments hit the anvil at full speed and re-break
  s.d_min = 0.5e-3;                             // fewer, larger fragments keep the test short
  Lane lane2(copper(), s, 21);
  InitialBody b = box_body(Vec3::Constant(1.5e-3), Vec3(0, 0, 1.5e-3 + 1e-5), Vec3(0, 0, -60), -1);
  b.size = 3e-3;
  lane2.add(b);
  Lane& lane = lane2;
  const double e0 = lane.mechanical_energy();
  size_t checked = 0;
  while (lane.time() < 1e-4) {
    lane.step(1.0);
    // The ledger after every step.
    ASSERT_NEAR(lane.body_mass() + lane.fines_mass(), lane.initial_mass(), 1e-12 * lane.initial_mass());
    ++checked;
  }
  EXPECT_GT(checked, 10u);
  EXPECT_GT(lane.broken_count(), 1);  // the parent and at least one fragment
  EXPECT_LT(lane.max_mass_error(), 1e-12);
  EXPECT_NEAR(lane.body_mass() + lane.fines_mass(), lane.initial_mass(), 1e-12 * lane.initial_mass());
  EXPECT_LT(lane.energy_created(), 1e-2 * e0);
  EXPECT_LE(lane.mechanical_energy(), e0);
  for (const BodyView& v : lane.bodies()) EXPECT_TRUE(finite(v));
}

TEST(HardCases, RepeatedSubCriticalImpactsBreakAtThePredictedCount) {
  SimSettings s;
  s.gravity = 0;
  s.restitution = 0.5;
  const double E0 = 100.0;     // J/kg
  const double Ek = 0.5 * E0;  // each impact
  // Model prediction: apply eqs. 4-5 until an impact exceeds the threshold.
  const int predicted = model::impacts_to_failure(copper().gamma, E0, Ek, 50);
  ASSERT_GT(predicted, 2);
  ASSERT_LE(predicted, 50);
  Lane lane(copper(), s, 4);
  const double h = 2.5e-3;
  const Vec3 start(0, 0, h + 1e-5);
  const double v = std::sqrt(2 * Ek);
  lane.add(box_body(Vec3::Constant(h), start, Vec3(0, 0, -v), E0));
  double last_damage = 0;
  int impacts = 0;
  // Each wait is bounded by simulated time (one flight and rebound take about 0.1 ms at this
  // speed), so that a regression fails the test instead of hanging it.
  const double kMaxWait = 0.05;  // s
  while (lane.broken_count() == 0 && impacts < 50) {
    const size_t n = lane.events().size();
    const double t_wait = lane.time();
    while (lane.events().size() == n && lane.time() < t_wait + kMaxWait) lane.step(1.0);
    ASSERT_GT(lane.events().size(), n) << "no impact within " << kMaxWait << " s after impact " << impacts;
    ++impacts;
    const ContactEvent& e = lane.events().back();
    EXPECT_NEAR(e.specific_energy_a, Ek, 1e-3 * Ek);
    if (lane.broken_count()) break;
    EXPECT_GT(e.damage_after_a, last_damage);
    last_damage = e.damage_after_a;
    const double t_sep = lane.time();
    while (lane.bodies_in_contact() > 0 && lane.time() < t_sep + kMaxWait) lane.step(1.0);
    ASSERT_EQ(lane.bodies_in_contact(), 0) << "still in contact " << kMaxWait << " s after impact " << impacts;
    lane.relaunch(0, start, Vec3(0, 0, -v));
  }
  EXPECT_EQ(impacts, predicted);
}

DropSpec small_scene(int count) {
  scene::DropScene sc = scene::default_drop_scene();
  sc.spec.count = count;
  sc.spec.seed = 7;
  sc.spec.time_limit = 3e-4;
  sc.spec.settings.d_min = 1e-3;  // few fragments: a short test
  scene::ImpactChoice c;
  c.probability = 0.9;
  scene::apply_impact(sc, c, "test");
  return sc.spec;
}

TEST(Determinism, SameResultForOneAndTwoThreadsAndAPinnedHash) {
  const DropSpec spec = small_scene(4);
  const DropResult a = run_drop(spec, 1);
  const DropResult b = run_drop(spec, 2);
  EXPECT_EQ(a.state_hash, b.state_hash);
  EXPECT_EQ(a.steps, b.steps);
  int broken = 0;
  for (const auto& p : a.particles) broken += p.broken;
  EXPECT_GT(broken, 0);
  EXPECT_LT(a.max_mass_error_relative, 1e-12);
  // Pinned: changes only when the physics changes (update deliberately, with the reason).
  // 2026-12-12: fragmenter speed-up (initial weights keep seeds in their own cells, bounded Newton
  // steps) changes the fragments, hence the hash (was 0x1bd5c0f02f3ea9d9; then 0xbe62d2920f98e77f).
  // Issue 10: the step bound by what a body can reach (StepBound::Approach) takes other steps
  // after the first impact; issue 9: the second-generation fragmenter (planned pieces, plane
  // cuts, power levels) changes every cell (fragmenter alone: 0xf5788b8b79d5fb9c; step rule
  // alone: 0xf4839d975bc9f4db). 2026-12-17: anvil_normal_approach and refine_gaps on by default
  // and fragment_hull_vertices = 24 (both options take longer steps after the breakage, the cap
  // changes the fragments' contacts); the previous defaults keep their hash, below.
  // 2026-12-17 (fourth pass): the event point is the contact patch's centre and the step cap
  // 1 us (the first impacts' energies change where the solver's first impulse was off-centre,
  // every step after the approach changes); with the event point and cap of before the
  // previous value 0xa8a7aca66e9b79f9 comes out (below).
  // Then (review) the anvil's whole top face as the patch's other side (a tilted normal put its
  // corners apart, was 0x6d092af2134c89a8) and the breakage's point carried to the pose after
  // the step.
  // 2026-12-17 (fifth pass): free-flight steps (max_free_time_step) and the 2 us cap; with the
  // free step off and the 1 us cap the previous value 0x84e3d715d670be94 comes out (below).
  // 2026-12-18 (sixth pass): band skipping (skip_band_pairs) leaves out the narrowphase of pairs
  // proven apart inside the contact breaking band (their points never reach the solver), so
  // manifolds are created later and hold no band points, which changes the solver's batches
  // and order and which points a full manifold keeps (with it off the previous value
  // 0x59e02a6167350eec comes out).
  // 2026-12-20 (seventh pass): a pair's separating axis is kept in the frame of its first body
  // (body_frame_axes), so fragments turning together keep their gap along it: fewer GJK
  // queries and other skip decisions inside the band and other refined gaps, hence other
  // manifolds and steps (with it off the previous value 0x50e6d499e51a4c31 comes out, below).
  // 2026-12-20 (tenth pass): a pair that sets the step also has its closing rate bounded along
  // its contact normal or separating axis (axis_closing_rate), and a body over the anvil counts
  // only its spin's share along the normal: longer steps in the breaking lanes, so every step
  // after the first breakage changes (with it off the previous value 0xa13e484e96a0f725 comes
  // out, below).
  // 2026-12-21 (eleventh pass): the broadphase's boxes reach ahead of the bodies' motion
  // (broadphase_prediction 0.25): this scene's pairs are found in the same order, so its hash is
  // unchanged; the default drop's changes (Determinism.BroadphasePredictionChangesOnlyThePairs
  // Order pins a scene where it does).
  // 2026-12-21 (twelfth pass): the broadphase's boxes cover the bodies at their current poses,
  // not also their predicted poses (broadphase_swept_boxes off), and sleeping bodies' boxes are
  // not recomputed: this scene's pairs are again found in the same order, so its hash is
  // unchanged (Determinism.UnsweptBoxesChangeOnlyThePairsOrder pins one where it is not).
  EXPECT_EQ(a.state_hash, 0xc3bba09c01078cb4ULL) << std::hex << a.state_hash;
}

// Two runs of one scene whose pairs Bullet meets in another order: the state's rounding
// differs (another hash), the breakages, the fragment counts and the exact mass do not.
void expect_only_rounding_differs(const DropResult& a, const DropResult& b) {
  EXPECT_NE(a.state_hash, b.state_hash);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t k = 0; k < a.particles.size(); ++k) {
    EXPECT_EQ(a.particles[k].broken, b.particles[k].broken) << k;
    EXPECT_EQ(a.particles[k].fragments, b.particles[k].fragments) << k;
  }
  EXPECT_LT(a.max_mass_error_relative, 1e-12);
}

TEST(Determinism, UnsweptBoxesChangeOnlyThePairsOrder) {
  // Without swept boxes the broadphase leaves out the pairs whose boxes overlap only through
  // a body's predicted pose; none of them can hold a contact point at the current poses. Where
  // the pairs' order reaches the solver (the narrowphase run inside the contact band) the
  // state's rounding differs, the breakages, the fragments and the mass do not. Pinned for 1
  // and 2 threads.
  DropSpec spec = small_scene(4);
  spec.settings.skip_band_pairs = false;
  const DropResult a = run_drop(spec, 1);
  EXPECT_EQ(a.state_hash, run_drop(spec, 2).state_hash);
  spec.settings.broadphase_swept_boxes = true;
  const DropResult b = run_drop(spec, 1);
  expect_only_rounding_differs(a, b);
  EXPECT_LT(a.kinetic_energy_created, 1e-6 * a.impact_energy) << b.kinetic_energy_created;
  EXPECT_EQ(a.state_hash, 0x339bbe608dbcf98cULL) << std::hex << a.state_hash;
}

TEST(Determinism, BroadphasePredictionChangesOnlyThePairsOrder) {
  // The broadphase's boxes reaching ahead of the bodies' motion (broadphase_prediction) change
  // when Bullet finds a pair, not which pairs touch: where that order reaches the solver (here,
  // with the narrowphase run inside the contact band, every manifold is made at its pair's first
  // visit) the state's rounding differs, the breakages and the mass do not. Pinned for 1 and 2
  // threads.
  DropSpec spec = small_scene(4);
  spec.settings.skip_band_pairs = false;
  spec.settings.broadphase_swept_boxes = true;  // Bullet's swept boxes, as pinned then
  const DropResult a = run_drop(spec, 1);
  EXPECT_EQ(a.state_hash, run_drop(spec, 2).state_hash);
  spec.settings.broadphase_prediction = 0.0;
  const DropResult b = run_drop(spec, 1);
  expect_only_rounding_differs(a, b);
  EXPECT_EQ(a.state_hash, 0x55c685bc5445fbf8ULL) << std::hex << a.state_hash;
}

// The small scene without the rules that came after the pinned values below: the closing rate
// along an axis (tenth pass), the broadphase's prediction (eleventh pass) and its boxes at the
// current poses (twelfth pass).
DropSpec earlier_small_scene() {
  DropSpec spec = small_scene(4);
  spec.settings.axis_closing_rate = false;
  spec.settings.broadphase_prediction = 0.0;
  spec.settings.broadphase_swept_boxes = true;
  return spec;
}

TEST(Determinism, FullClosingRateKeepsThePreviousPinnedHash) {
  // The tenth pass's other changes (Bullet's CCD pass reads only the translation, the lanes'
  // order on the threads) change nothing: with the full closing-rate bound the seventh to ninth
  // passes' hash comes out.
  DropSpec spec = earlier_small_scene();
  const DropResult a = run_drop(spec, 1);
  EXPECT_EQ(a.state_hash, run_drop(spec, 2).state_hash);
  EXPECT_EQ(a.state_hash, 0xa13e484e96a0f725ULL) << std::hex << a.state_hash;
}

TEST(Determinism, WorldFrameAxesKeepThePreviousPinnedHash) {
  // The seventh pass's other changes (the separation test's fast path ahead of Bullet's
  // needsCollision on a compact copy of the bodies' centroids, the step bound's compact sweep)
  // change nothing: with the axes in the world frame the sixth pass's hash comes out.
  DropSpec spec = earlier_small_scene();
  spec.settings.body_frame_axes = false;
  const DropResult a = run_drop(spec, 1);
  EXPECT_EQ(a.state_hash, run_drop(spec, 2).state_hash);
  EXPECT_EQ(a.state_hash, 0x50e6d499e51a4c31ULL) << std::hex << a.state_hash;
}

TEST(Determinism, NarrowphaseInTheBandKeepsThePreviousPinnedHash) {
  DropSpec spec = earlier_small_scene();
  spec.settings.skip_band_pairs = false;
  spec.settings.body_frame_axes = false;
  const DropResult a = run_drop(spec, 1);
  EXPECT_EQ(a.state_hash, run_drop(spec, 2).state_hash);
  EXPECT_EQ(a.state_hash, 0x59e02a6167350eecULL) << std::hex << a.state_hash;
}

TEST(Determinism, CappedFreeFlightAndPreviousCapKeepTheirPinnedHash) {
  DropSpec spec = earlier_small_scene();
  spec.settings.max_time_step = 1e-6;
  spec.settings.max_free_time_step = 1e-6;
  spec.settings.skip_band_pairs = false;
  spec.settings.body_frame_axes = false;
  const DropResult a = run_drop(spec, 1);
  EXPECT_EQ(a.state_hash, run_drop(spec, 2).state_hash);
  EXPECT_EQ(a.state_hash, 0x84e3d715d670be94ULL) << std::hex << a.state_hash;
}

TEST(Determinism, PreviousEventPointAndCapKeepTheirPinnedHash) {
  DropSpec spec = earlier_small_scene();
  spec.settings.event_point = EventPoint::Impulse;
  spec.settings.max_time_step = 2e-6;
  spec.settings.max_free_time_step = 2e-6;  // every step capped, as then
  spec.settings.skip_band_pairs = false;
  spec.settings.body_frame_axes = false;
  EXPECT_EQ(run_drop(spec, 2).state_hash, 0xa8a7aca66e9b79f9ULL);
}

TEST(Determinism, PreviousStepBoundsKeepTheirPinnedHashes) {
  // With both options off (the fragments' hulls capped at 48 and the impulse-weighted event
  // point as before) the previous
  // default's hash comes out, with only the anvil option the
  // option's pinned hash: the refined gaps and the quiescence test past the anvil's edge change
  // nothing else. The same on 1 and 2 threads.
  // 2026-12-18 (sixth pass): the step bound read a pair's cached separation bound with its two
  // sides swapped whenever its sweep met the bodies in the other order than the broadphase (an
  // older, much-turned body then made the bound too large; `Followup.PairBoundOfASpinning
  // OlderBodyStopsTheApproach`). Without refined gaps the cached bound sets more steps, so these
  // two changed (were 0xd69f252a6ebcaf53 and 0xfa4f8eb40d0755e2); the default's did not.
  DropSpec spec = earlier_small_scene();
  spec.settings.refine_gaps = false;
  spec.settings.anvil_normal_approach = false;
  spec.settings.fragment_hull_vertices = 0;
  spec.settings.event_point = EventPoint::Impulse;  // and the event point and step cap of then
  spec.settings.max_time_step = 2e-6;
  spec.settings.max_free_time_step = 2e-6;
  spec.settings.skip_band_pairs = false;
  const DropResult a = run_drop(spec, 1);
  EXPECT_EQ(a.state_hash, run_drop(spec, 2).state_hash);
  EXPECT_EQ(a.state_hash, 0x879611110a012cc1ULL) << std::hex << a.state_hash;
  spec.settings.anvil_normal_approach = true;
  EXPECT_EQ(run_drop(spec, 2).state_hash, 0xbe7679f13a538a27ULL);
}

TEST(Determinism, OwnSizeStepRuleReproducesThePreviousPinnedHash) {
  // The separation bound, the sweep-based release and the cached energies of ballistic bodies
  // change nothing: with the old step rule the hash of the old rule comes out (checked on the
  // first-generation fragmenter against 0xbe62d2920f98e77f; with the second-generation one the
  // old rule gives 0xf5788b8b79d5fb9c, the value pinned before the step rule changed).
  DropSpec spec = earlier_small_scene();
  spec.settings.step_bound = StepBound::OwnSize;
  spec.settings.fragment_hull_vertices = 0;  // fragments' hulls capped at max_hull_vertices only, as then
  spec.settings.max_time_step = 2e-6;        // and the step cap of then
  spec.settings.max_free_time_step = 2e-6;
  spec.settings.event_point = EventPoint::Impulse;
  spec.settings.skip_band_pairs = false;
  EXPECT_EQ(run_drop(spec, 2).state_hash, 0xf5788b8b79d5fb9cULL);
}

}  // namespace
}  // namespace breaksim::sim
