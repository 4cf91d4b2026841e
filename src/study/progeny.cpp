#include "study/progeny.hpp"

#include <algorithm>
#include <cmath>

#include "core/size_distribution.hpp"
#include "fragmenter/fragmenter.hpp"
#include "model/tavares.hpp"

namespace breaksim::study {

ProgenyPsd progeny_psd(const scene::DropScene& sc, const sim::DropResult& r) {
  ProgenyPsd out;
  const double L = sc.spec.size;
  out.sieves = fragmenter::fine_sieves(L, sc.spec.settings.d_min);  // 2^(1/8) grid with the model's anchors
  out.model_passing.assign(out.sieves.size(), 0.0);
  std::vector<double> sizes, masses, rsizes, rmasses;
  double mass = 0;
  for (const sim::DropParticle& p : r.particles) {
    if (!p.broken) continue;
    ++out.broken;
    const SizeDistribution d = model::progeny_distribution(sc.spec.material, L, p.t10_target, sc.spec.settings.progeny_model);
    for (size_t k = 0; k < out.sieves.size(); ++k) out.model_passing[k] += p.mass * d.passing(out.sieves[k]);
    mass += p.mass;
    sizes.insert(sizes.end(), p.progeny_sizes.begin(), p.progeny_sizes.end());
    masses.insert(masses.end(), p.progeny_masses.begin(), p.progeny_masses.end());
    rsizes.insert(rsizes.end(), p.progeny_sizes.begin(), p.progeny_sizes.end());
    rmasses.insert(rmasses.end(), p.progeny_masses.begin(), p.progeny_masses.end());
    sizes.insert(sizes.end(), p.fines_sizes.begin(), p.fines_sizes.end());
    masses.insert(masses.end(), p.fines_masses.begin(), p.fines_masses.end());
  }
  if (out.broken == 0) {
    out.passing.assign(out.sieves.size(), 0.0);
    out.resolved.assign(out.sieves.size(), 0.0);
    return out;
  }
  for (double& v : out.model_passing) v /= mass;
  out.passing = passing_of(out.sieves, sizes, masses);
  out.resolved = passing_of(out.sieves, rsizes, rmasses);
  out.t10 = passing_of({L / 10}, sizes, masses)[0];
  out.t10_resolved = passing_of({L / 10}, rsizes, rmasses)[0];
  // Standard error of the mass-weighted mean over particles: sqrt(sum m_i^2 (p_i - p)^2) / sum m_i.
  out.standard_error.assign(out.sieves.size(), 0.0);
  if (out.broken > 1) {
    std::vector<double> ss(out.sieves.size(), 0.0);
    double msum = 0;
    for (const sim::DropParticle& p : r.particles) {
      if (!p.broken) continue;
      std::vector<double> sz = p.progeny_sizes, ms = p.progeny_masses;
      sz.insert(sz.end(), p.fines_sizes.begin(), p.fines_sizes.end());
      ms.insert(ms.end(), p.fines_masses.begin(), p.fines_masses.end());
      const std::vector<double> pi = passing_of(out.sieves, sz, ms);
      for (size_t k = 0; k < out.sieves.size(); ++k)
        ss[k] += p.mass * p.mass * (pi[k] - out.passing[k]) * (pi[k] - out.passing[k]);
      msum += p.mass;
    }
    const double n = out.broken;
    for (size_t k = 0; k < ss.size(); ++k) out.standard_error[k] = std::sqrt(ss[k] * n / (n - 1)) / msum;
  }
  for (size_t k = 0; k < out.sieves.size(); ++k) {
    const double gap = std::abs(out.passing[k] - out.model_passing[k]);
    out.max_error_points = std::max(out.max_error_points, gap);
    if (gap > std::max(2.0, 1.96 * out.standard_error[k])) out.consistent = false;
  }
  return out;
}

}  // namespace breaksim::study
