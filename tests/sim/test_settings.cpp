// The simulation owns its settings: one field table (names, ranges, output keys), checked at every
// entry (Lane, run_drop); a lane's exception reaches the caller with its type.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "core/error.hpp"
#include "scene/drop_scene.hpp"
#include "scene/materials.hpp"
#include "sim/drop.hpp"
#include "sim/lane.hpp"
#include "sim/settings.hpp"

namespace breaksim::sim {
namespace {

const model::Material& copper() {
  static const model::Material m = scene::load_material("copper_ore");
  return m;
}

// The InputError message of f(), or "" if it does not throw one.
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SettingsTable, EveryFieldOnceWithItsKeys) {
  std::set<std::string> names, keys;
  for (const SettingField& f : setting_fields()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_TRUE(keys.insert(f.json_key).second) << f.json_key;
    EXPECT_EQ(find_setting(f.name), &f);
    EXPECT_NE(std::string(f.doc), "") << f.name;
  }
  EXPECT_EQ(names.size(), 37u);  // every member of SimSettings
  EXPECT_EQ(find_setting("no_such_setting"), nullptr);
  const SimSettings d;
  EXPECT_EQ(std::get<std::string>(setting_value(d, *find_setting("contact_energy"))), "effective_mass");
  EXPECT_EQ(std::get<std::string>(setting_value(d, *find_setting("progeny"))), "beta");
  EXPECT_EQ(std::get<double>(setting_value(d, *find_setting("gravity"))), 9.81);
  EXPECT_EQ(std::get<int>(setting_value(d, *find_setting("solver_iterations"))), 100);
  EXPECT_EQ(std::get<bool>(setting_value(d, *find_setting("rebreak"))), true);
  SimSettings s;
  const SettingChoice& c = std::get<SettingChoice>(find_setting("spawn_velocity")->member);
  EXPECT_TRUE(c.set(s, "pre_impact"));
  EXPECT_EQ(s.spawn_velocity, SpawnVelocity::PreImpact);
  EXPECT_FALSE(c.set(s, "sideways"));
  EXPECT_EQ(c.choices(), "\"post_loading\" or \"pre_impact\"");
}

TEST(SettingsTable, DefaultsPassEveryRealRejectsNaNAndItsBounds) {
  EXPECT_NO_THROW(validate_settings(SimSettings{}, "test"));
  for (const SettingField& f : setting_fields()) {
    const auto* m = std::get_if<double SimSettings::*>(&f.member);
    if (!m) continue;
    SimSettings s;
    s.** m = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NE(input_error([&] { validate_settings(s, "test"); }).find(std::string("settings.") + f.name), std::string::npos)
        << f.name;
    s.** m = std::numeric_limits<double>::infinity();
    EXPECT_NE(input_error([&] { validate_settings(s, "test"); }), "") << f.name;
    if (f.lo > -1e300) {  // just below the lower bound (or at it, if open)
      s = SimSettings{};
      s.** m = f.lo_open ? f.lo : f.lo - 1e-3 * std::max(1.0, std::abs(f.lo));
      if (!(f.zero_allowed && s.**m == 0)) {
        EXPECT_NE(input_error([&] { validate_settings(s, "test"); }), "") << f.name;
      }
    }
  }
  SimSettings s;
  s.min_time_step = 2 * s.max_time_step;  // the one rule between fields
  EXPECT_NE(input_error([&] { validate_settings(s, "x"); }).find("settings.min_time_step"), std::string::npos);
  s = SimSettings{};
  s.max_hull_vertices = 0;  // no cap
  EXPECT_NO_THROW(validate_settings(s, "x"));
  s.max_hull_vertices = 4;
  EXPECT_NE(input_error([&] { validate_settings(s, "x"); }).find("max_hull_vertices"), std::string::npos);
}

TEST(SettingsAtEntry, LaneRejectsWhatWouldDivideByZeroOrNeverEnd) {
  SimSettings s;
  s.anvil_poisson_ratio = 1;  // 1 - nu^2 = 0 in the contact stiffness
  EXPECT_NE(input_error([&] { Lane lane(copper(), s, 1); }).find("settings.anvil_poisson_ratio"), std::string::npos);
  s = SimSettings{};
  s.solver_tolerance = -1;
  EXPECT_NE(input_error([&] { Lane lane(copper(), s, 1); }).find("settings.solver_tolerance"), std::string::npos);
  s = SimSettings{};
  s.rest_time = std::nan("");
  EXPECT_NE(input_error([&] { Lane lane(copper(), s, 1); }).find("settings.rest_time"), std::string::npos);
  s = SimSettings{};
  s.restitution_velocity_threshold = -1e-3;
  EXPECT_NE(input_error([&] { Lane lane(copper(), s, 1); }).find("restitution_velocity_threshold"), std::string::npos);
  EXPECT_NE(input_error([&] { Lane lane(copper(), SimSettings{}, 1, AnvilDefinition::box(0.0)); }).find("anvil"),
            std::string::npos);
  EXPECT_NO_THROW(Lane(copper(), SimSettings{}, 1, AnvilDefinition::none()));
}

// The fragmenter's settings travel in SimSettings::fragmenter; d_min and impact_refinement are
// the simulation's own, and the whole is checked at the simulation's entry.
TEST(SettingsAtEntry, FragmenterSettingsAreCheckedWithTheSimulations) {
  SimSettings s;
  s.d_min = 0.4e-3;
  s.impact_refinement = 0.25;
  s.fragmenter.d_min = 1.0;  // never used: the simulation's d_min is the single source
  s.fragmenter.impact_refinement = 7.0;
  s.fragmenter.max_cells = 1234;
  const fragmenter::FragmenterSettings f = fragmenter_settings(s);
  EXPECT_EQ(f.d_min, 0.4e-3);
  EXPECT_EQ(f.impact_refinement, 0.25);
  EXPECT_EQ(f.max_cells, 1234);
  EXPECT_NO_THROW(validate_settings(s, "test"));
  s.fragmenter.max_cells = 1;
  EXPECT_EQ(input_error([&] { validate_settings(s, "test"); }), "test: fragmenter.max_cells: must be in [2, 200000]");
  EXPECT_NE(input_error([&] { Lane lane(copper(), s, 1); }).find("fragmenter.max_cells"), std::string::npos);
  s = SimSettings{};
  s.fragmenter.volume_tolerance = std::nan("");
  EXPECT_NE(input_error([&] { Lane lane(copper(), s, 1); }).find("fragmenter.volume_tolerance: must be finite"),
            std::string::npos);
}

// Breaks one cube on the anvil with settings `s`; the lane's fines records and bodies after it.
struct Broken {
  std::vector<FinesRecord> fines;
  std::vector<BodyView> bodies;
};
Broken break_one(const SimSettings& s) {
  Lane lane(copper(), s, 11);
  InitialBody b;
  b.shape = transformed(make_box(Vec3::Constant(2.5e-3)), Mat3::Identity(), Vec3(0, 0, 2.5e-3 + 1e-5));
  b.velocity = Vec3(0, 0, -20);
  b.fracture_energy = 10.0;
  b.size = 5e-3;
  lane.add(b);
  while (lane.broken_count() == 0 && lane.time() < 1e-3) lane.step(1.0);
  EXPECT_EQ(lane.broken_count(), 1);
  return {lane.fines(), lane.bodies()};
}

TEST(SettingsAtEntry, TheLaneCutsWithItsFragmenterSettings) {
  const Broken base = break_one(SimSettings{});
  ASSERT_EQ(base.fines.size(), 1u);
  const fragmenter::FragmenterSettings d;
  // The lumped fines mass is recorded as fines_classes entries: 8 by default, here 3; the cells
  // are the same (the classes only split the record), so the real fine cells match too.
  SimSettings three;
  three.fragmenter.fines_classes = 3;
  const Broken b3 = break_one(three);
  ASSERT_EQ(b3.fines.size(), 1u);
  EXPECT_EQ(base.fines[0].masses.size() - b3.fines[0].masses.size(), static_cast<size_t>(d.fines_classes - 3));
  EXPECT_EQ(base.bodies.size(), b3.bodies.size());
  // Another plan changes the fragments: another shape factor turns sizes into other volumes.
  SimSettings other_plan;
  other_plan.fragmenter.shape_factor = 0.3;
  const Broken nc = break_one(other_plan);
  bool differ = nc.bodies.size() != base.bodies.size();
  for (size_t i = 0; !differ && i < nc.bodies.size(); ++i) differ = nc.bodies[i].mass != base.bodies[i].mass;
  EXPECT_TRUE(differ);
  // The fragmenter's own d_min and impact_refinement are not used: the same fragments.
  SimSettings ignored;
  ignored.fragmenter.d_min = 1e-3;
  ignored.fragmenter.impact_refinement = 0.0;
  const Broken ig = break_one(ignored);
  ASSERT_EQ(ig.bodies.size(), base.bodies.size());
  for (size_t i = 0; i < ig.bodies.size(); ++i) EXPECT_EQ(ig.bodies[i].mass, base.bodies[i].mass);
}

DropSpec tiny_drop() {
  scene::DropScene sc = scene::default_drop_scene();
  sc.spec.count = 2;
  sc.spec.time_limit = 1e-4;
  return sc.spec;
}

TEST(SettingsAtEntry, RunDropChecksItsSettingsBeforeAnyLane) {
  DropSpec spec = tiny_drop();
  spec.settings.rest_linear_speed = -1;
  EXPECT_NE(input_error([&] { run_drop(spec, 1); }).find("settings.rest_linear_speed"), std::string::npos);
  spec = tiny_drop();
  spec.count = 0;
  EXPECT_NE(input_error([&] { run_drop(spec, 1); }).find("count"), std::string::npos);
}

TEST(LaneErrors, KeepTheirTypeAcrossThreads) {
  // A shape the lane rejects (not convex: a vertex pushed inside) is found inside each lane: the
  // caller gets an InputError (exit 2), named with the lane, from any thread count.
  DropSpec spec = tiny_drop();
  spec.shape = make_box(Vec3(1, 1, 1));
  spec.shape.vertices[0] *= 0.1;
  spec.random_orientation = false;
  for (int threads : {1, 2}) {
    const std::string what = input_error([&] { run_drop(spec, threads); });
    EXPECT_EQ(what.rfind("drop ", 0), 0u) << what;
    EXPECT_NE(what.find("particle shape"), std::string::npos) << what;
  }
}

TEST(LaneResult, OneLaneAloneMatchesTheSameLaneInARun) {
  const DropSpec spec = tiny_drop();
  const LaneResult one = run_drop_lane(spec, 1);
  const DropResult all = run_drop(spec, 2);
  EXPECT_EQ(one.particle.state_hash, all.particles[1].state_hash);
  EXPECT_EQ(one.events.size(), all.events[1].size());
  EXPECT_TRUE(one.snapshots.empty());  // none asked for
  EXPECT_LE(one.max_mass_error, all.max_mass_error_relative);
  DropSpec snap = spec;
  snap.snapshot_interval = 2e-5;
  const LaneResult s = run_drop_lane(snap, 1);
  EXPECT_GE(s.snapshots.size(), 4u);
  EXPECT_EQ(s.particle.state_hash, one.particle.state_hash);  // recording never changes the steps
}

}  // namespace
}  // namespace breaksim::sim
