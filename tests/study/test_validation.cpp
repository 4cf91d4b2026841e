// The validation statistics called directly (no binary): intervals, one row of statistics from a
// hand-made drop result, the progeny distribution, the pooled gap, the output columns.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "model/tavares.hpp"
#include "scene/drop_scene.hpp"
#include "study/progeny.hpp"
#include "study/validation.hpp"

namespace breaksim::study {
namespace {

TEST(Validation, ClopperPearsonClosedForms) {
  // k = 0 and k = n have closed forms: upper = 1 - (alpha/2)^(1/n), lower = (alpha/2)^(1/n).
  const FractionInterval none = clopper_pearson_95(10, 0);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_NEAR(none.high, 1 - std::pow(0.025, 0.1), 1e-12);
  const FractionInterval all = clopper_pearson_95(10, 10);
  EXPECT_NEAR(all.low, std::pow(0.025, 0.1), 1e-12);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
  // Symmetry: the interval of k of n mirrors that of n - k.
  const FractionInterval a = clopper_pearson_95(48, 7), b = clopper_pearson_95(48, 41);
  EXPECT_NEAR(a.low, 1 - b.high, 1e-12);
  EXPECT_NEAR(a.high, 1 - b.low, 1e-12);
  EXPECT_LT(a.low, 7.0 / 48);
  EXPECT_GT(a.high, 7.0 / 48);
  // More trials, narrower interval.
  const FractionInterval wide = clopper_pearson_95(10, 5), narrow = clopper_pearson_95(1000, 500);
  EXPECT_GT(wide.high - wide.low, 3 * (narrow.high - narrow.low));
}

// Four drops: two broken (each into two fragments, one with fines), two rebounding.
sim::DropResult four_drops(double mass) {
  sim::DropResult r;
  const double absorbed[] = {10.0, 20.0, 30.0, 60.0};
  for (int i = 0; i < 4; ++i) {
    sim::DropParticle p;
    p.lane = i;
    p.mass = mass;
    p.absorbed_specific_energy = absorbed[i];
    p.broken = i >= 2;
    if (p.broken) {
      p.t10_target = i == 2 ? 10.0 : 30.0;
      p.progeny_sizes = {4e-3, i == 2 ? 3e-4 : 2e-3};
      p.progeny_masses = {0.7 * mass, 0.2 * mass};
      p.fines_sizes = {1e-4};
      p.fines_masses = {0.1 * mass};
    } else {
      p.progeny_sizes = {5.47e-3};
      p.progeny_masses = {mass};
      p.rebound_energy_ratio = 0.2 + 0.1 * i;
    }
    r.particles.push_back(p);
  }
  r.max_mass_error_relative = 3e-15;
  r.steps = 1234;
  r.lane_seconds = 0.5;
  return r;
}

TEST(Validation, EnergyRowFromADropResult) {
  const scene::DropScene sc = scene::default_drop_scene();
  const sim::DropResult r = four_drops(1e-4);
  const EnergyRow row = energy_row(sc, r, 4);
  EXPECT_EQ(row.particles, 4);
  EXPECT_EQ(row.broken, 2);
  EXPECT_DOUBLE_EQ(row.fraction_broken, 0.5);
  EXPECT_DOUBLE_EQ(row.absorbed_mean, 30.0);
  // Sample standard deviation of 10, 20, 30, 60: sqrt(1400 / 3).
  EXPECT_NEAR(row.absorbed_sd, std::sqrt(1400.0 / 3.0), 1e-9);
  EXPECT_DOUBLE_EQ(row.ci95_low, clopper_pearson_95(4, 2).low);
  EXPECT_DOUBLE_EQ(row.ci95_high, clopper_pearson_95(4, 2).high);
  double p0 = 0;
  for (double e : {10.0, 20.0, 30.0, 60.0}) p0 += model::breakage_probability(sc.spec.material, sc.spec.size, e);
  EXPECT_NEAR(row.model_P0_absorbed, p0 / 4, 1e-15);
  EXPECT_EQ(row.model_inside_ci, row.model_P0_absorbed >= row.ci95_low && row.model_P0_absorbed <= row.ci95_high);
  EXPECT_DOUBLE_EQ(row.model_t10, 20.0);               // equal masses: the mean of 10 and 30
  EXPECT_NEAR(row.rebound_energy_ratio, 0.25, 1e-15);  // unbroken only: (0.2 + 0.3) / 2
  EXPECT_EQ(row.steps, 1234u);
  EXPECT_DOUBLE_EQ(row.mass_error_relative, 3e-15);
  EXPECT_DOUBLE_EQ(row.wall_seconds, 0.5);
  EXPECT_EQ(row.sieves.size(), row.passing.size());
}

TEST(Validation, ProgenyDistributionOfTheBrokenParticles) {
  const scene::DropScene sc = scene::default_drop_scene();
  const ProgenyPsd psd = progeny_psd(sc, four_drops(1e-4));
  EXPECT_EQ(psd.broken, 2);
  ASSERT_EQ(psd.passing.size(), psd.sieves.size());
  ASSERT_EQ(psd.resolved.size(), psd.sieves.size());
  // The progeny of the two broken particles: 70 % at 4 mm, 20 % at 0.3 or 2 mm, 10 % fines at
  // 0.1 mm. Passing L/10 = 0.547 mm: the 0.3 mm fragment of one and both fines, fragments +
  // fines: t10 = (0.2 + 0.1 + 0.1) / 2.
  EXPECT_NEAR(psd.t10, 20.0, 1e-9);
  // Fragments only: 0.2 of the 1.8 of fragments.
  EXPECT_NEAR(psd.t10_resolved, 100.0 * 0.2 / 1.8, 1e-9);
  for (size_t k = 0; k < psd.sieves.size(); ++k) {
    EXPECT_GE(psd.passing[k], 0.0);
    EXPECT_LE(psd.passing[k], 100.0 + 1e-9);
    if (psd.sieves[k] < 3e-4) {
      EXPECT_NEAR(psd.passing[k], 10.0, 1e-9);  // only the fines (0.2 of 2)
    }
    if (k > 0) {
      EXPECT_LE(psd.passing[k], psd.passing[k - 1] + 1e-12);  // sieves descend
    }
    EXPECT_GE(psd.standard_error[k], 0.0);
  }
  EXPECT_GT(psd.max_error_points, 0.0);
  // No broken particle: empty distributions.
  sim::DropResult none = four_drops(1e-4);
  for (sim::DropParticle& p : none.particles) p.broken = false;
  const ProgenyPsd empty = progeny_psd(sc, none);
  EXPECT_EQ(empty.broken, 0);
  for (double v : empty.passing) EXPECT_EQ(v, 0.0);
}

TEST(Validation, PooledGapWeightsTheRowsByBrokenCount) {
  MaterialResult m;
  EnergyRow a, b, c;
  a.broken = 1;
  a.sieves = {2e-3, 1e-3};
  a.passing = {50, 10};
  a.model_passing = {40, 10};  // +10 points at the first size
  b.broken = 3;
  b.sieves = a.sieves;
  b.passing = {40, 20};
  b.model_passing = {40, 10};  // +10 points at the second size
  c.broken = 0;                // not pooled
  m.rows = {a, b, c};
  const PooledPsdGap g = pooled_psd_gap(m);
  EXPECT_EQ(g.broken, 4);
  EXPECT_DOUBLE_EQ(g.gap_points, 7.5);  // (3 x 10) / 4 at the second size
}

TEST(Validation, OneColumnTableDrivesTheOutputs) {
  const std::vector<EnergyColumn>& cols = energy_columns();
  std::set<std::string> json, csv;
  for (const EnergyColumn& c : cols) {
    EXPECT_TRUE(json.insert(c.json_key).second) << c.json_key;
    EXPECT_TRUE(csv.insert(c.csv_key).second) << c.csv_key;
  }
  for (const char* k : {"steps", "psd_consistent", "nominal_energy_J_per_kg", "wall_seconds"}) EXPECT_TRUE(csv.count(k)) << k;
  EnergyRow r;
  r.steps = 77;
  r.broken = 3;
  for (const EnergyColumn& c : cols) {
    if (std::string(c.csv_key) == "steps") {
      EXPECT_EQ(std::get<std::uint64_t>(c.value(r)), 77u);
    }
    if (std::string(c.csv_key) == "broken") {
      EXPECT_EQ(std::get<int>(c.value(r)), 3);
    }
  }
}

TEST(Validation, ReducedRunIsDeterministicAndIndependentOfThreads) {
  scene::DropScene base = scene::default_drop_scene();
  base.spec.stop_after_first_impact = true;
  // Every drop then absorbs its nominal energy v^2/2, whatever its orientation.
  base.spec.settings.contact_energy = sim::ContactEnergy::CentroidApproach;
  const std::vector<double> energies = validation_energies(base.spec.material, base.spec.size, 3);
  ASSERT_EQ(energies.size(), 3u);
  EXPECT_LT(energies[0], energies[1]);
  EXPECT_LT(energies[1], energies[2]);
  // The end energies are at P0 = 0.1 % and 99.99 %.
  EXPECT_NEAR(model::breakage_probability(base.spec.material, base.spec.size, energies[0]), 1e-3, 1e-9);
  EXPECT_NEAR(model::breakage_probability(base.spec.material, base.spec.size, energies[2]), 0.9999, 1e-9);
  const MaterialResult one = run_validation(base, energies, 4, 1, {});
  const MaterialResult two = run_validation(base, energies, 4, 2, {});
  ASSERT_EQ(one.rows.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(one.rows[k].broken, two.rows[k].broken);
    EXPECT_EQ(one.rows[k].absorbed_mean, two.rows[k].absorbed_mean);
    EXPECT_EQ(one.rows[k].t10, two.rows[k].t10);
    EXPECT_EQ(one.rows[k].steps, two.rows[k].steps);
    EXPECT_LT(one.rows[k].mass_error_relative, 1e-12);
    EXPECT_EQ(one.rows[k].particles, 4);
  }
  // At P0 = 0.1 % and 99.99 % the four drops almost surely (99.6 %) all keep / all break.
  EXPECT_EQ(one.rows[0].broken, 0);
  EXPECT_EQ(one.rows[2].broken, 4);
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(one.rows[k].absorbed_mean, energies[k], 1e-3 * energies[k]);
  EXPECT_EQ(one.material, "copper_ore");
}

}  // namespace
}  // namespace breaksim::study
