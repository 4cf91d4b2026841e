#include "cli/validation.hpp"

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>

#include "cli/drop_report.hpp"
#include "core/hash.hpp"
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

MaterialResult run_validation(const scene::DropScene& base, const std::vector<double>& energies, int particles,
                              int threads, const std::function<void(const std::string&, int, int, int)>& progress) {
  MaterialResult out;
  out.material = base.spec.material.name;
  const model::Material& mat = base.spec.material;
  const double L = base.spec.size;
  for (size_t k = 0; k < energies.size(); ++k) {
    scene::DropScene sc = base;
    sc.spec.count = particles;
    // Independent drops per material and energy: the seed mixes both in.
    Fnv1a name_hash;
    name_hash.add(out.material);
    sc.spec.seed = (base.spec.seed * 1000003ULL + k) ^ name_hash.h;
    scene::ImpactChoice c;
    c.energy = energies[k];
    scene::apply_impact(sc, c, "validation energy");
    auto prog = [&](int done, int) {
      if (progress) progress(out.material, static_cast<int>(k), done, particles);
    };
    const sim::DropResult r = sim::run_drop(sc.spec, threads, prog);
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
    row.wall_seconds = r.wall_seconds;
    row.steps = r.steps;
    out.rows.push_back(std::move(row));
  }
  return out;
}

}  // namespace breaksim::cli
