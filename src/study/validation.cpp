#include "study/validation.hpp"
#include "core/random.hpp"

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/normal.hpp>
#include <algorithm>
#include <cmath>

#include "study/progeny.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "scene/materials.hpp"
#include <set>
#include <string>
#include "core/hash.hpp"
#include "model/tavares.hpp"

namespace breaksim::study {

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

}  // namespace

FractionInterval clopper_pearson_95(int n, int broken) {
  using B = boost::math::binomial_distribution<double>;
  FractionInterval ci;
  ci.low = B::find_lower_bound_on_p(n, broken, 0.025, B::clopper_pearson_exact_interval);
  ci.high = B::find_upper_bound_on_p(n, broken, 0.025, B::clopper_pearson_exact_interval);
  return ci;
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
  const FractionInterval ci = clopper_pearson_95(particles, row.broken);
  row.ci95_low = ci.low;
  row.ci95_high = ci.high;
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

const std::vector<EnergyColumn>& energy_columns() {
  using V = std::variant<double, int, bool, std::uint64_t>;
  static const std::vector<EnergyColumn> columns{
      {"nominal_energy_J_per_kg", "nominal_energy_J_per_kg", [](const EnergyRow& r) -> V { return r.nominal_energy; }},
      {"absorbed_energy_mean_J_per_kg", "absorbed_mean_J_per_kg", [](const EnergyRow& r) -> V { return r.absorbed_mean; }},
      {"absorbed_energy_sd_J_per_kg", "absorbed_sd_J_per_kg", [](const EnergyRow& r) -> V { return r.absorbed_sd; }},
      {"particles", "particles", [](const EnergyRow& r) -> V { return r.particles; }},
      {"broken", "broken", [](const EnergyRow& r) -> V { return r.broken; }},
      {"fraction_broken", "fraction_broken", [](const EnergyRow& r) -> V { return r.fraction_broken; }},
      {"ci95_low", "ci95_low", [](const EnergyRow& r) -> V { return r.ci95_low; }},
      {"ci95_high", "ci95_high", [](const EnergyRow& r) -> V { return r.ci95_high; }},
      {"model_P0_nominal", "model_P0_nominal", [](const EnergyRow& r) -> V { return r.model_P0_nominal; }},
      {"model_P0_absorbed", "model_P0_absorbed", [](const EnergyRow& r) -> V { return r.model_P0_absorbed; }},
      {"model_inside_ci95", "model_inside_ci95", [](const EnergyRow& r) -> V { return r.model_inside_ci; }},
      {"t10", "t10", [](const EnergyRow& r) -> V { return r.t10; }},
      {"t10_resolved", "t10_resolved", [](const EnergyRow& r) -> V { return r.t10_resolved; }},
      {"model_t10", "model_t10", [](const EnergyRow& r) -> V { return r.model_t10; }},
      {"max_psd_error_points", "max_psd_error_points", [](const EnergyRow& r) -> V { return r.max_psd_error_points; }},
      {"psd_consistent", "psd_consistent", [](const EnergyRow& r) -> V { return r.psd_consistent; }},
      {"mass_error_relative", "mass_error_relative", [](const EnergyRow& r) -> V { return r.mass_error_relative; }},
      {"rebound_energy_ratio", "rebound_energy_ratio", [](const EnergyRow& r) -> V { return r.rebound_energy_ratio; }},
      {"steps", "steps", [](const EnergyRow& r) -> V { return r.steps; }},
      {"wall_seconds", "wall_seconds", [](const EnergyRow& r) -> V { return r.wall_seconds; }},
  };
  return columns;
}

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

PooledPsdGap pooled_psd_gap(const MaterialResult& res) {
  std::vector<double> gap;
  int nb = 0;
  for (const EnergyRow& r : res.rows) {
    if (r.broken == 0) continue;
    gap.resize(r.sieves.size(), 0.0);
    for (size_t k = 0; k < r.sieves.size(); ++k) gap[k] += r.broken * (r.passing[k] - r.model_passing[k]);
    nb += r.broken;
  }
  double g = 0;
  for (double x : gap) g = std::max(g, std::abs(x) / std::max(1, nb));
  return {g, nb};
}

MaterialResult run_validation(const scene::DropScene& base, const std::vector<double>& energies, int particles, int threads,
                              const std::function<void(int, int)>& progress) {
  return std::move(run_validations({base}, {energies}, particles, threads, progress).front());
}

ValidationPlan plan_validation(const scene::DropScene& base, const std::vector<std::string>& materials,
                               const std::vector<double>& energies, int energy_count, int particles, bool follow,
                               bool allow_long_run) {
  if (particles < 1) throw InputError("--particles: must be at least 1");
  if (energies.empty() && energy_count < 1) throw InputError("--energy-count: must be at least 1");
  if (materials.empty()) throw InputError("--materials: give at least one material");
  ValidationPlan plan;
  plan.particles = particles;
  std::set<std::string> files;
  for (const std::string& name : materials) {
    plan.materials.push_back(scene::load_material(name));
    if (!files.insert(safe_file_name(plan.materials.back().name)).second) {
      throw InputError("--materials: two materials named '" + plan.materials.back().name + "' (their outputs would collide)");
    }
  }
  for (const model::Material& m : plan.materials) {
    if (!energies.empty()) {
      for (double e : energies) {
        if (!(e > 0 && e < model::emax(m, base.spec.size))) {
          throw InputError("--energies: " + std::to_string(e) + " J/kg is outside (0, Emax) for " + m.name);
        }
      }
      plan.energies.push_back(energies);
    } else {
      plan.energies.push_back(validation_energies(m, base.spec.size, energy_count));
    }
    plan.total_drops += static_cast<int>(plan.energies.back().size()) * particles;
    plan.bases.push_back(base);
    plan.bases.back().spec.material = m;
    plan.bases.back().spec.stop_after_first_impact = !follow;
  }
  if (follow) {  // followed until rest: bound the run like a drop of all the particles
    for (size_t m = 0; m < plan.materials.size(); ++m) {
      for (double e : plan.energies[m]) {
        scene::DropScene sc = plan.bases[m];
        sc.spec.count = std::min(plan.total_drops, 100000);
        scene::ImpactChoice c;
        c.energy = e;
        scene::apply_impact(sc, c, "--energies");
        scene::check_run_length(sc.spec, allow_long_run, "--allow-long-run");
      }
    }
  }
  return plan;
}

std::vector<MaterialResult> run_plan(const ValidationPlan& plan, int threads, const std::function<void(int, int)>& progress) {
  return run_validations(plan.bases, plan.energies, plan.particles, threads, progress);
}

}  // namespace breaksim::study
