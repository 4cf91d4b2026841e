// The repeated-impact, settings-study and fragmenter-study experiments called directly.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "model/tavares.hpp"
#include "scene/drop_scene.hpp"
#include "scene/materials.hpp"
#include "sim/settings.hpp"
#include "study/fragment_study.hpp"
#include "study/repeated.hpp"
#include "study/settings_study.hpp"

namespace breaksim::study {
namespace {

TEST(Repeated, CountsAndHistogramsAgreeWithTheRows) {
  const scene::DropScene base = scene::default_drop_scene();
  const model::Material& mat = base.spec.material;
  const int max_impacts = 30;
  const RepeatedCase rc = run_repeated_impacts(mat, base.spec, 0.7, 3, 1, max_impacts);
  EXPECT_EQ(rc.material, mat.name);
  EXPECT_NEAR(rc.impact_energy, 0.7 * model::e50(mat, base.spec.size), 1e-12 * rc.impact_energy);
  ASSERT_EQ(rc.rows.size(), 3u);
  ASSERT_EQ(rc.histogram_simulated.size(), static_cast<size_t>(max_impacts) + 2);
  int broken = 0, agree = 0;
  for (const RepeatedParticle& p : rc.rows) {
    EXPECT_GT(p.fracture_energy, 0.0);
    broken += p.broke;
    EXPECT_EQ(p.broke, p.impacts_simulated > 0);
    if (p.broke) {
      EXPECT_LE(p.impacts_simulated, max_impacts);
      // The last impact broke it: its energy exceeded the threshold the damage law leaves.
      EXPECT_GT(p.absorbed, 0.0);
    }
    // Face-down, the same pose at every relaunch: every particle absorbs the same energy, at
    // most v^2/2 (the effective mass of a contact is below the particle's).
    EXPECT_NEAR(p.absorbed, rc.rows.front().absorbed, 1e-9 * p.absorbed);
    EXPECT_LE(p.absorbed, rc.impact_energy * (1 + 1e-9));
    EXPECT_GT(p.absorbed, 0.5 * rc.impact_energy);
    agree += p.broke ? p.impacts_simulated == p.impacts_model : p.impacts_model < 0;
    if (p.impacts_model_nominal > 0) {
      EXPECT_LE(p.impacts_model_nominal, max_impacts);
    }
  }
  EXPECT_EQ(rc.broken, broken);
  EXPECT_EQ(rc.same_count_as_model, agree);
  EXPECT_EQ(std::accumulate(rc.histogram_simulated.begin(), rc.histogram_simulated.end(), 0), 3);
  EXPECT_EQ(std::accumulate(rc.histogram_model.begin(), rc.histogram_model.end(), 0), 3);
  EXPECT_EQ(std::accumulate(rc.histogram_model_nominal.begin(), rc.histogram_model_nominal.end(), 0), 3);
  EXPECT_EQ(rc.histogram_simulated.back(), 3 - broken);
  // Same seed, same result.
  const RepeatedCase again = run_repeated_impacts(mat, base.spec, 0.7, 3, 1, max_impacts);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(again.rows[i].impacts_simulated, rc.rows[i].impacts_simulated);
  EXPECT_THROW(run_repeated_impacts(mat, base.spec, 1.5, 3, 1, max_impacts), InputError);
  EXPECT_THROW(run_repeated_impacts(mat, base.spec, 0.5, 0, 1, max_impacts), InputError);
}

TEST(SettingsStudy, ScoreAgainstTheReference) {
  Errors ref;
  ref.rebound = 0.30;
  Errors e;
  e.breakage_deviation = 0.5;
  e.t10_error = 0.2;  // 0.4 of its target
  e.psd_gap = 3.0;    // 1.5 of its target: the largest
  e.rebound = 0.305;  // 0.5 of its target
  score_against_reference(e, ref);
  EXPECT_NEAR(e.rebound_error, 0.005, 1e-12);
  EXPECT_NEAR(e.normalised, 1.5, 1e-12);
  e.rebound = 0.33;
  score_against_reference(e, ref);
  EXPECT_NEAR(e.normalised, 3.0, 1e-9);  // now the rebound: 0.03 / 0.01
}

TEST(SettingsStudy, FollowupComparison) {
  FollowStats a;
  a.passing = {100, 50, 10};
  a.secondary_events = 20;
  a.secondary_energy = 1.0;
  a.rebreaks = 8;
  a.kinetic_end = 2.0;
  a.impact = 10.0;
  a.created = 1e-3;
  a.mass_error = 1e-14;
  a.steps = 100;
  FollowStats b = a;
  b.mass_error = 2e-14;
  b.steps = 50;
  const FollowStats t = totals({a, b});
  EXPECT_EQ(t.secondary_events, 40);
  EXPECT_EQ(t.steps, 150u);
  EXPECT_DOUBLE_EQ(t.mass_error, 2e-14);  // the largest, not the sum
  // Against itself: no error but the energy created (1e-4 of the impact energy).
  const FollowErrors same = compare({a, b}, {a, b});
  EXPECT_EQ(same.psd, 0.0);
  EXPECT_EQ(same.events, 0.0);
  EXPECT_NEAR(same.created, 1e-4, 1e-15);
  EXPECT_NEAR(same.normalised, 1e-4 / followup_tolerance::kTolCreated, 1e-12);
  FollowStats c = a;
  c.passing = {100, 53, 10};  // 3 points off at one size
  c.secondary_events = 23;    // 15 % more
  const FollowErrors off = compare({c}, {a});
  EXPECT_DOUBLE_EQ(off.psd, 3.0);
  EXPECT_NEAR(off.events, 0.15, 1e-12);
  EXPECT_NEAR(off.normalised, 3.0 / followup_tolerance::kTolPsdPoints, 1e-12);
}

TEST(SettingsStudy, FollowupNoiseIsThePairedSpreadOverTheDrops) {
  // Reference drops with 10, 0, 30 secondary events; a setting with 14, 0, 26: the totals
  // agree (40), the drops differ by 4, 0, -4: noise sqrt(32) / 40.
  FollowStats r;
  r.lane_events = {10, 0, 30};
  r.lane_energy = {1.0, 0.0, 3.0};
  r.secondary_events = 40;
  r.secondary_energy = 4.0;
  FollowStats a = r;
  a.lane_events = {14, 0, 26};
  a.lane_energy = {1.5, 0.0, 2.5};
  const FollowErrors e = compare({a}, {r});
  EXPECT_EQ(e.events, 0.0);
  EXPECT_NEAR(e.events_noise, std::sqrt(32.0) / 40.0, 1e-12);
  EXPECT_NEAR(e.energy_noise, std::sqrt(0.5) / 4.0, 1e-12);
  // Pooled over materials, the drops of each are paired with the same drops of the reference.
  const FollowErrors pooled = compare({a, r}, {r, r});
  EXPECT_NEAR(pooled.events_noise, std::sqrt(32.0) / 80.0, 1e-12);
  EXPECT_EQ(compare({r}, {r}).events_noise, 0.0);
}

TEST(SettingsStudy, FaceOnClosedFormSeparatesTheEventPoints) {
  // The patch centre gives v^2/8 at every start gap (the closed-form test's 1e-6); the
  // impulse-weighted point of the rule before is low where the first step lands at zero depth.
  const model::Material mat = scene::load_material("copper_ore");
  sim::SimSettings s;
  EXPECT_LT(face_on_error(mat, s), 1e-6);
  s.event_point = sim::EventPoint::Impulse;
  const double impulse = face_on_error(mat, s);
  EXPECT_GT(impulse, followup_tolerance::kTolFaceOn);
  // In the study it is an error like the others: over its tolerance it dominates.
  FollowStats a;
  a.impact = 1.0;
  a.face_on_error = impulse;
  EXPECT_NEAR(compare({a}, {a}).normalised, impulse / followup_tolerance::kTolFaceOn, 1e-12);
}

TEST(SettingsStudy, EvaluateIsIndependentOfThreadsAndConservesMass) {
  const std::vector<model::Material> mats{scene::load_material("copper_ore")};
  Config two{"default", sim::SimSettings{}, 2}, one{"threads=1", sim::SimSettings{}, 1};
  const Errors a = evaluate(mats, two, 3, 2, 1), b = evaluate(mats, one, 3, 2, 1);
  EXPECT_EQ(a.breakage_deviation, b.breakage_deviation);
  EXPECT_EQ(a.t10_error, b.t10_error);
  EXPECT_EQ(a.psd_gap, b.psd_gap);
  EXPECT_EQ(a.rebound, b.rebound);
  EXPECT_GE(a.breakage_deviation, 0.0);
  EXPECT_LT(a.mass_error, 1e-12);
  EXPECT_GT(a.rebound, 0.0);  // 3 drops at P0 = 0.1 %: unbroken ones rebound
  EXPECT_LT(a.rebound, 1.0);  // restitution 0.5: they lose energy
  EXPECT_GT(a.wall, 0.0);
  // Another seed, other drops.
  const Errors c = evaluate(mats, two, 3, 2, 2);
  EXPECT_NE(c.rebound, a.rebound);
}

TEST(SettingsStudy, FollowupOfOneMaterial) {
  const std::vector<model::Material> mats{scene::load_material("copper_ore")};
  const std::vector<FollowStats> st = run_followup(mats, sim::SimSettings{}, 2, 1, 1e-4);
  ASSERT_EQ(st.size(), 1u);
  const FollowStats& f = st[0];
  ASSERT_EQ(f.passing.size(), f.sieves.size());
  for (size_t k = 1; k < f.passing.size(); ++k) EXPECT_LE(f.passing[k], f.passing[k - 1] + 1e-12);
  EXPECT_GT(f.impact, 0.0);
  EXPECT_LE(f.kinetic_end, f.impact);     // breakage and contacts never create energy
  EXPECT_LT(f.created, 1e-3 * f.impact);  // the solver's bound (hard cases)
  EXPECT_LT(f.mass_error, 1e-12);
  EXPECT_GT(f.steps, 0u);
  const FollowErrors self = compare(st, st);
  EXPECT_EQ(self.psd, 0.0);
  EXPECT_EQ(self.kinetic, 0.0);
}

TEST(FragmentStudy, CaseStatisticsOverSeeds) {
  FragmentStudySetup setup;
  setup.size = 5.47e-3;
  setup.parent = scaled_to_sieve_size(make_box(Vec3(1, 1, 1)), setup.size);
  setup.settings.learn_shape = false;
  setup.seeds = 2;
  FragmentCase c;
  c.material = scene::load_material("copper_ore");
  c.probability = 0.5;
  c.energy = model::energy_at_probability(c.material, setup.size, 0.5);
  c.t10 = model::t10(c.material, setup.size, c.energy);
  const FragmentCaseResult r = run_fragment_case(setup, c);
  ASSERT_FALSE(r.sieves.empty());
  ASSERT_EQ(r.mean.size(), r.sieves.size());
  ASSERT_EQ(r.spread_sd.size(), r.sieves.size());
  double worst = 0;
  for (size_t k = 0; k < r.sieves.size(); ++k) {
    EXPECT_GE(r.mean[k], 0.0);
    EXPECT_LE(r.mean[k], 100.0 + 1e-9);
    worst = std::max(worst, std::abs(r.mean[k] - r.target[k]));
  }
  EXPECT_DOUBLE_EQ(r.max_mean_error, worst);
  // The anchor L/10 is on the grid; its error is the mean minus the target there.
  ASSERT_TRUE(r.anchor_error(setup.size, 10).has_value());
  EXPECT_FALSE(r.anchor_error(setup.size, 3.3).has_value());
  // The fragments of each seed hold at most the parent's volume (the rest are fines).
  for (int seed = 1; seed <= 2; ++seed) {
    double v = 0;
    int n = 0;
    for (const FragmentCell& f : r.cells) {
      if (f.seed != seed) continue;
      v += f.volume_fraction;
      ++n;
    }
    EXPECT_GT(n, 1);
    EXPECT_LE(v, 1.0 + 1e-9);
    EXPECT_GT(v, 0.5);
  }
  EXPECT_NEAR(r.mean_fragments, static_cast<double>(r.cells.size()) / 2, 1e-12);
  EXPECT_GT(r.median_cpu_ms, 0.0);
}

TEST(FragmentStudy, RandomSurfacePointIsOnTheSurface) {
  const ConvexPolyhedron cube = make_box(Vec3(0.5, 0.5, 0.5));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Vec3 p = random_surface_point(cube, seed);
    EXPECT_NEAR(p.cwiseAbs().maxCoeff(), 0.5, 1e-12) << seed;
  }
  EXPECT_NE(random_surface_point(cube, 1), random_surface_point(cube, 2));
}

// --repeats: the settings' runs again round after round; a setting's CPU time becomes the median
// of its runs, only the first `count` settings repeat, and a run that does not reproduce the
// first one's results is refused (here a fake follow-up, so the outcome is known exactly).
TEST(SettingsStudy, RepeatedFollowupTakesTheMedianAndRefusesNondeterminism) {
  std::vector<FollowConfig> grid(3);
  grid[0].name = "a";
  grid[1].name = "b";
  grid[2].name = "noise floor";
  grid[1].settings.max_time_step = 1e-6;
  std::vector<FollowStats> first(3);
  for (auto& f : first) f.steps = 10;
  first[0].cpu = 5.0;
  first[1].cpu = 1.0;
  first[2].cpu = 7.0;
  int calls = 0;
  std::vector<std::string> told;
  auto follow = [&](const sim::SimSettings& s) {
    ++calls;
    FollowStats r;
    r.steps = 10;
    r.cpu = s.max_time_step == 1e-6 ? 2.0 + calls : 1.0 + calls;  // a: 2, 4; b: 4, 6
    return std::vector<FollowStats>{r};
  };
  const auto runs =
      repeat_followup(grid, 2, 3, first, follow, [&](int r, const std::string& n) { told.push_back(std::to_string(r) + n); });
  EXPECT_EQ(calls, 4);  // two more runs of the first two settings, round after round
  EXPECT_EQ(told, (std::vector<std::string>{"2a", "2b", "3a", "3b"}));
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0], (std::vector<double>{5.0, 2.0, 4.0}));
  EXPECT_EQ(runs[1], (std::vector<double>{1.0, 4.0, 6.0}));
  EXPECT_EQ(runs[2], (std::vector<double>{7.0}));
  EXPECT_EQ(first[0].cpu, 4.0);
  EXPECT_EQ(first[1].cpu, 4.0);
  EXPECT_EQ(first[2].cpu, 7.0);  // not repeated
  // A repeat with other results (steps) is an error naming the setting.
  auto drifting = [&](const sim::SimSettings&) {
    FollowStats r;
    r.steps = 11;
    return std::vector<FollowStats>{r};
  };
  try {
    repeat_followup(grid, 2, 2, first, drifting);
    FAIL() << "a nondeterministic repeat was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(repeat_followup(grid, 2, 0, first, follow), InputError);
  std::vector<FollowStats> short_first(2);
  EXPECT_THROW(repeat_followup(grid, 2, 2, short_first, follow), std::invalid_argument);
  EXPECT_THROW(repeat_followup(grid, 4, 2, first, follow), std::invalid_argument);
}

}  // namespace
}  // namespace breaksim::study
