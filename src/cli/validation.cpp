#include "cli/validation.hpp"

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>

#include "cli/drop_report.hpp"
#include "core/hash.hpp"
#include "core/random.hpp"
#include "model/tavares.hpp"

namespace breaksim::cli {

std::vector<double> validation_energies(const model::Material& m, double size, int count) {
  const boost::math::normal n;
  const double z0 = boost::math::quantile(n, 1e-3), z1 = boost::math::quantile(n, 0.9999);
  std::vector<double> E;
  for (int k = 0; k < count; ++k) {
    const double z = count > 1 ? z0 + (z1 - z0) * k / (count - 1) : 0.5 * (z0 + z1);
    E.push_back(model::energy_at_probability(m, size, boost::math::cdf(n, z)));
  }
  return E;
}

namespace {

// The drop test of one material at one energy (independent drops per material and energy: the
// seed mixes both in).
scene::DropScene energy_scene(const scene::DropScene& base, double energy, size_t k, int particles) {
  scene::DropScene sc = base;
  sc.spec.count = particles;
  Fnv1a name_hash;
  name_hash.add(base.spec.material.name);
  sc.spec.seed = validation_case_seed(base.spec.seed, k, name_hash.h);
  scene::ImpactChoice c;
  c.energy = energy;
  scene::apply_impact(sc, c, "validation energy");
  return sc;
}

EnergyRow energy_row(const scene::DropScene& sc, const sim::DropResult& r, int particles) {
  const model::Material& mat = sc.spec.material;
  const double L = sc.spec.size;
  EnergyRow row;
  row.nominal_energy = sc.nominal_energy;
  row.particles = particles;
  double sum = 0, sum2 = 0, p0 = 0, rebound = 0, t10_mass = 0, t10w = 0;
  int unbroken = 0;
  for (const sim::DropParticle& p : r.particles) {
    row.broken += p.broken;
    sum += p.absorbed_specific_energy;
    sum2 += p.absorbed_specific_energy * p.absorbed_specific_energy;
    p0 += model::breakage_probability(mat, L, p.absorbed_specific_energy);
    if (p.broken) {
      t10w += p.mass * p.t10_target;
      t10_mass += p.mass;
    } else {
      rebound += p.rebound_energy_ratio;
      ++unbroken;
    }
  }
  const double n = particles;
  row.absorbed_mean = sum / n;
  row.absorbed_sd = particles > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0;
  row.fraction_broken = row.broken / n;
  using B = boost::math::binomial_distribution<double>;
  row.ci95_low = B::find_lower_bound_on_p(n, row.broken, 0.025, B::clopper_pearson_exact_interval);
  row.ci95_high = B::find_upper_bound_on_p(n, row.broken, 0.025, B::clopper_pearson_exact_interval);
  row.model_P0_nominal = model::breakage_probability(mat, L, sc.nominal_energy);
  row.model_P0_absorbed = p0 / n;
  row.model_inside_ci = row.model_P0_absorbed >= row.ci95_low && row.model_P0_absorbed <= row.ci95_high;
  row.model_t10 = t10_mass > 0 ? t10w / t10_mass : 0.0;
  const ProgenyPsd psd = progeny_psd(sc, r);
  row.sieves = psd.sieves;
  row.model_passing = psd.model_passing;
  row.passing = psd.passing;
  row.max_psd_error_points = psd.max_error_points;
  row.psd_consistent = psd.consistent;
  row.t10 = psd.t10;
  row.t10_resolved = psd.t10_resolved;
  row.mass_error_relative = r.max_mass_error_relative;
  row.rebound_energy_ratio = unbroken > 0 ? rebound / unbroken : 0.0;
  row.wall_seconds = r.lane_seconds;
  row.steps = r.steps;
  return row;
}

}  // namespace

std::vector<MaterialResult> run_validations(const std::vector<scene::DropScene>& bases,
                                            const std::vector<std::vector<double>>& energies, int particles, int threads,
                                            const std::function<void(int, int)>& progress) {
  std::vector<scene::DropScene> scenes;
  std::vector<sim::DropSpec> specs;
  for (size_t m = 0; m < bases.size(); ++m) {
    for (size_t k = 0; k < energies[m].size(); ++k) {
      scenes.push_back(energy_scene(bases[m], energies[m][k], k, particles));
      specs.push_back(scenes.back().spec);
    }
  }
  const std::vector<sim::DropResult> rs = sim::run_drops(specs, threads, progress);
  std::vector<MaterialResult> out;
  size_t j = 0;
  for (size_t m = 0; m < bases.size(); ++m) {
    MaterialResult mr;
    mr.material = bases[m].spec.material.name;
    for (size_t k = 0; k < energies[m].size(); ++k, ++j) mr.rows.push_back(energy_row(scenes[j], rs[j], particles));
    out.push_back(std::move(mr));
  }
  return out;
}

MaterialResult run_validation(const scene::DropScene& base, const std::vector<double>& energies, int particles,
                              int threads, const std::function<void(int, int)>& progress) {
  return std::move(run_validations({base}, {energies}, particles, threads, progress).front());
}

}  // namespace breaksim::cli
