#include "model/tavares.hpp"

#include <boost/math/special_functions/beta.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/tools/roots.hpp>
#include <algorithm>
#include "core/assert.hpp"
#include <cmath>
#include <vector>

namespace breaksim::model {

double e50(const Material& m, double L) {
  BREAKSIM_ASSERT(L > 0);
  return m.E_inf * (1.0 + std::pow(m.d0 / L, m.phi));  // eq. 3
}

double emax(const Material& m, double L) { return m.emax_ratio * e50(m, L); }

namespace {
// The argument of eq. 1's erf at E in (0, Emax): z = (ln E* - ln E50) / sqrt(2 sigma^2), with
// E* from eq. 2.
double erf_argument(const Material& m, double L, double E, double Emax) {
  const double Estar = Emax * E / (Emax - E);  // eq. 2
  return (std::log(Estar) - std::log(e50(m, L))) / std::sqrt(2.0 * m.sigma2);
}
}  // namespace

double breakage_probability(const Material& m, double L, double E) {
  if (!(E > 0)) return 0.0;
  const double Emax = emax(m, L);
  if (E >= Emax) return 1.0;
  return 0.5 * (1.0 + boost::math::erf(erf_argument(m, L, E, Emax)));  // eq. 1
}

double energy_at_probability(const Material& m, double L, double P) {
  BREAKSIM_ASSERT(P > 0 && P < 1);
  const double Emax = emax(m, L);
  // Invert eq. 1 for E*, then eq. 2 for E.
  const double Estar = e50(m, L) * std::exp(std::sqrt(2.0 * m.sigma2) * boost::math::erf_inv(2.0 * P - 1.0));
  return Estar * Emax / (Emax + Estar);
}

double fracture_energy_from_uniform(const Material& m, double L, double u) { return energy_at_probability(m, L, u); }

double sample_fracture_energy(const Material& m, double L, Rng& rng) {
  return fracture_energy_from_uniform(m, L, uniform_open01(rng));
}

double damage(double gamma, double r) {
  BREAKSIM_ASSERT(gamma > 0);
  if (!(r > 0)) return 0.0;
  if (r >= 1.0) return 1.0;
  const double a = 5.0 / (2.0 * gamma);
  // h(D) = D^a (2g + 5 - 5D) - 2g r is increasing on [0,1], h(0) < 0 < h(1) (eq. 4 rearranged).
  auto h = [&](double D) { return std::pow(D, a) * (2.0 * gamma + 5.0 - 5.0 * D) - 2.0 * gamma * r; };
  std::uintmax_t iters = 200;
  const auto [lo, hi] = boost::math::tools::toms748_solve(h, 0.0, 1.0, -2.0 * gamma * r, 2.0 * gamma * (1.0 - r),
                                                          boost::math::tools::eps_tolerance<double>(52), iters);
  return 0.5 * (lo + hi);
}

ImpactOutcome apply_impact(double gamma, double threshold, double Ek) {
  ImpactOutcome out;
  if (Ek > threshold) {
    out.broke = true;
    out.damage = 1.0;
    out.threshold = threshold;
    return out;
  }
  out.damage = damage(gamma, Ek / threshold);
  out.threshold = threshold * (1.0 - out.damage);  // eq. 5
  return out;
}

int impacts_to_failure(double gamma, double E0, double Ek, int max_impacts) {
  int n = 0;
  for (double En = E0; n < max_impacts;) {
    ++n;
    const ImpactOutcome r = apply_impact(gamma, En, Ek);
    if (r.broke) return n;
    En = r.threshold;
  }
  return max_impacts + 1;
}

double e50b(const Material& m, double L, double Ek, E50bReading reading) {
  BREAKSIM_ASSERT(Ek > 0);
  const double P = breakage_probability(m, L, Ek);
  // P0(E50b) = P0(Ek)/2: the median of the fracture energies below Ek (eq. 7, corrected), i.e.
  // erf(u) = P - 1 with u = (ln E50b* - ln E50) / sqrt(2 sigma^2).
  double u = 0.0;
  if (P - 1.0 > -1.0) {
    u = boost::math::erf_inv(P - 1.0);
  } else {
    // Far in the lower tail (P0 below ~1e-16) P - 1 rounds to -1 and erf_inv overflows: take the
    // tail from erfc instead, erf_inv(P - 1) = -erfc_inv(P), and where even erfc underflows, the
    // median of a normal variate conditioned below z: z - ln 2 / (2 |z|) (Mills ratio).
    const double z = erf_argument(m, L, Ek, emax(m, L));
    const double tail = 0.5 * boost::math::erfc(-z);
    u = tail > 0 ? -boost::math::erfc_inv(tail) : z - std::log(2.0) / (2.0 * std::abs(z));
  }
  const double x = e50(m, L) * std::exp(std::sqrt(2.0 * m.sigma2) * u);
  if (reading == E50bReading::LiteralEq7) return x;
  const double Emax = emax(m, L);
  return x * Emax / (Emax + x);
}

double t10(const Material& m, double L, double Ek, E50bReading reading) {
  if (!(Ek > 0)) return 0.0;
  return m.A * (1.0 - std::exp(-m.b_prime * Ek / e50b(m, L, Ek, reading)));  // eq. 6
}

double tn(const Material& m, double t10_percent, size_t i) {
  BREAKSIM_ASSERT(i < kTnSizes.size());
  const double x = std::clamp(t10_percent / 100.0, 0.0, 1.0);
  return 100.0 * boost::math::ibeta(m.alpha[i], m.beta[i], x);  // eq. 9
}

std::array<double, 7> tn_all(const Material& m, double t10_percent) {
  std::array<double, 7> t{};
  for (size_t i = 0; i < t.size(); ++i) t[i] = tn(m, t10_percent, i);
  return t;
}

double gaudin_schuhmann_exponent(double t10_percent) { return std::log10(100.0 / t10_percent); }

SizeDistribution progeny_distribution(const Material& m, double L, double t10_percent, ProgenyModel model) {
  if (model == ProgenyModel::GaudinSchuhmann) {
    const double gm = gaudin_schuhmann_exponent(t10_percent);
    return SizeDistribution({0.1 * L, L}, {t10_percent, 100.0}, gm);
  }
  // Points (L/n, t_n) for n in {75, 50, 25, 10, 4, 2, 1.5, 1.2} and (L, 100), ascending in size.
  const auto t = tn_all(m, t10_percent);
  std::vector<std::pair<double, double>> pts;
  for (size_t i = 0; i < t.size(); ++i) pts.emplace_back(L / kTnSizes[i], t[i]);
  pts.emplace_back(L / 10.0, t10_percent);
  pts.emplace_back(L, 100.0);
  std::sort(pts.begin(), pts.end());
  std::vector<double> xs, ps;
  for (auto [x, p] : pts) {
    xs.push_back(x);
    // The fitted t_n can cross near the ends (e.g. t1.2 above 100 % is impossible, t_n not
    // ordered at extreme t10): enforce monotone passing so the table stays a distribution.
    ps.push_back(ps.empty() ? p : std::max(p, ps.back()));
  }
  ps.back() = 100.0;
  return SizeDistribution(std::move(xs), std::move(ps));
}

}  // namespace breaksim::model
