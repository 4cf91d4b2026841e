#include "study/fragment_study.hpp"
#include "core/statistics.hpp"
#include "core/random.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <time.h>

#include "core/size_distribution.hpp"
#include "model/tavares.hpp"

namespace breaksim::study {
namespace {

// CPU time of the calling thread (unit: ms): what a parent costs, whatever else the machine runs.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

Vec3 random_surface_point(const ConvexPolyhedron& p, std::uint64_t seed) {
  Rng rng(impact_direction_seed(seed));
  std::normal_distribution<double> g;
  Vec3 d(g(rng), g(rng), g(rng));
  d.normalize();
  const Vec3 c = mass_properties(p).centroid;
  double t = 1e300;
  for (size_t f = 0; f < p.faces.size(); ++f) {
    Vec3 n;
    double off;
    face_plane(p, f, n, off);
    const double cn = n.dot(d);
    if (cn > 1e-12) t = std::min(t, (off - n.dot(c)) / cn);
  }
  return c + t * d;
}

std::optional<double> FragmentCaseResult::anchor_error(double L, double ratio) const {
  for (size_t k = 0; k < sieves.size(); ++k) {
    if (std::abs(sieves[k] - L / ratio) <= 1e-9 * L) return mean[k] - target[k];
  }
  return std::nullopt;
}

FragmentCaseResult run_fragment_case(const FragmentStudySetup& setup, const FragmentCase& c) {
  const double L = setup.size;
  const fragmenter::FragmenterSettings& st = setup.settings;
  const SizeDistribution target = model::progeny_distribution(c.material, L, c.t10);
  FragmentCaseResult out;
  out.sieves = fragmenter::fine_sieves(L, st.d_min);
  const std::vector<double>& sieves = out.sieves;
  std::vector<double> sum(sieves.size(), 0.0), sum2(sieves.size(), 0.0);
  double single = 0, nfr = 0, fines = 0, tess = 0, equiv = 0, t10sum = 0;
  std::vector<double> cpu;
  for (int seed = 1; seed <= setup.seeds; ++seed) {
    fragmenter::FragmentRequest rq{setup.parent, c.material.density, target, std::nullopt, static_cast<std::uint64_t>(seed)};
    if (setup.random_impact) rq.impact_point = random_surface_point(setup.parent, static_cast<std::uint64_t>(seed));
    const double c0 = thread_cpu_ms();
    const fragmenter::FragmentResult r = fragmenter::fragment(rq, st);
    cpu.push_back(thread_cpu_ms() - c0);
    const fragmenter::PsdComparison p = fragmenter::compare_psd(r, target, st.d_min, sieves);
    for (const auto& f : r.fragments) {
      out.cells.push_back({seed, f.volume / r.parent_volume, f.sieve_size / L, f.planned_size / L});
    }
    for (size_t k = 0; k < sieves.size(); ++k) {
      sum[k] += p.passing[k];
      sum2[k] += p.passing[k] * p.passing[k];
    }
    single += p.max_error;
    t10sum += p.t10;
    nfr += static_cast<double>(r.fragments.size());
    fines += 100.0 * r.fines.mass / r.parent_mass;
    tess += r.stats.tessellations;
    equiv += r.stats.tessellation_equivalents;
  }
  const double n = setup.seeds;
  for (size_t k = 0; k < sieves.size(); ++k) {
    const double mean = sum[k] / n, tgt = target.passing(sieves[k]);
    const double sd = setup.seeds > 1 ? std::sqrt(std::max(0.0, (sum2[k] - n * mean * mean) / (n - 1))) : 0.0;
    out.max_spread_sd = std::max(out.max_spread_sd, sd);
    if (std::abs(mean - tgt) > out.max_mean_error) {
      out.max_mean_error = std::abs(mean - tgt);
      out.at_size_over_L = sieves[k] / L;
    }
    out.target.push_back(tgt);
    out.mean.push_back(mean);
    out.spread_sd.push_back(sd);
  }
  out.mean_t10_error = std::abs(t10sum / n - target.passing(0.1 * L));
  out.mean_single_max_error = single / n;
  out.mean_fragments = nfr / n;
  out.mean_fines_percent = fines / n;
  out.mean_tessellations = tess / n;
  out.mean_tessellation_equivalents = equiv / n;
  out.mean_cpu_ms = std::accumulate(cpu.begin(), cpu.end(), 0.0) / n;
  out.median_cpu_ms = median(cpu);
  return out;
}

}  // namespace breaksim::study
