#include "core/size_distribution.hpp"

#include <cmath>
// Boost 1.74's pchip.hpp calls isnan unqualified; make std::isnan visible to it.
namespace boost::math::interpolators {
using std::isnan;
}
#include <boost/math/interpolators/pchip.hpp>
#include <sstream>

#include "core/error.hpp"

namespace breaksim {

struct SizeDistribution::Interp {
  std::vector<double> lx, lp;  // ln x, ln P
  std::unique_ptr<boost::math::interpolators::pchip<std::vector<double>>> pchip;
  double eval(double l) const {
    if (pchip) return (*pchip)(l);
    // piecewise linear in log-log
    size_t k = 1;
    while (k + 1 < lx.size() && lx[k] < l) ++k;
    const double t = (l - lx[k - 1]) / (lx[k] - lx[k - 1]);
    return lp[k - 1] + t * (lp[k] - lp[k - 1]);
  }
};

SizeDistribution::SizeDistribution(std::vector<double> sizes_m, std::vector<double> passing_percent, double tail_exponent)
    : x_(std::move(sizes_m)), p_(std::move(passing_percent)) {
  if (x_.size() != p_.size() || x_.size() < 2) {
    throw InputError("size distribution: need at least two (size, passing) points of equal count");
  }
  for (size_t i = 0; i < x_.size(); ++i) {
    std::ostringstream at;
    at << "size distribution point " << i << " (size " << x_[i] << " m, passing " << p_[i] << " %)";
    if (!(x_[i] > 0) || !std::isfinite(x_[i])) throw InputError(at.str() + ": size must be positive");
    if (!(p_[i] > 0) || !(p_[i] <= 100.0)) throw InputError(at.str() + ": passing must be in (0, 100]");
    if (i > 0 && !(x_[i] > x_[i - 1])) throw InputError(at.str() + ": sizes must increase strictly");
    if (i > 0 && p_[i] < p_[i - 1]) throw InputError(at.str() + ": distribution is not monotone");
  }
  if (p_.back() != 100.0) throw InputError("size distribution: the top size must pass 100 %");
  auto in = std::make_shared<Interp>();
  for (size_t i = 0; i < x_.size(); ++i) {
    in->lx.push_back(std::log(x_[i]));
    in->lp.push_back(std::log(p_[i]));
  }
  tail_m_ = tail_exponent >= 0 ? tail_exponent : (in->lp[1] - in->lp[0]) / (in->lx[1] - in->lx[0]);
  if (x_.size() >= 4) {
    std::vector<double> a = in->lx, b = in->lp;
    in->pchip = std::make_unique<boost::math::interpolators::pchip<std::vector<double>>>(std::move(a), std::move(b));
  }
  interp_ = std::move(in);
}

double SizeDistribution::passing(double x) const {
  if (!(x > 0)) return 0.0;
  if (x >= x_.back()) return 100.0;
  if (x <= x_.front()) return p_.front() * std::pow(x / x_.front(), tail_m_);
  return std::min(100.0, std::exp(interp_->eval(std::log(x))));
}

double SizeDistribution::size_at(double p) const {
  if (p >= 100.0) return x_.back();
  if (p <= p_.front()) {
    return tail_m_ > 0 ? x_.front() * std::pow(p / p_.front(), 1.0 / tail_m_) : x_.front();
  }
  // Bisection in log size between table points: passing() is monotone.
  double lo = std::log(x_.front()), hi = std::log(x_.back());
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    if (passing(std::exp(mid)) >= p) hi = mid;
    else lo = mid;
  }
  return std::exp(hi);
}

std::vector<double> sqrt2_sieve_series(double top, double bottom) {
  std::vector<double> s;
  const double r = std::sqrt(2.0);
  for (int k = 0;; ++k) {
    const double x = top / std::pow(r, k);
    if (x < bottom * (1 - 1e-12)) break;
    s.push_back(x);
  }
  return s;
}

std::vector<double> passing_of(const std::vector<double>& sieves, const std::vector<double>& sizes,
                               const std::vector<double>& masses) {
  double total = 0.0;
  for (double m : masses) total += m;
  std::vector<double> out;
  out.reserve(sieves.size());
  for (double s : sieves) {
    double pass = 0.0;
    for (size_t i = 0; i < sizes.size(); ++i) {
      if (sizes[i] <= s) pass += masses[i];
    }
    out.push_back(total > 0 ? 100.0 * pass / total : 0.0);
  }
  return out;
}

}  // namespace breaksim
