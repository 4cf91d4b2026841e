// The plan's walk along the mass axis (internal/plan.hpp), ShapeFactors and plan_fragments().
#include "fragmenter/internal/plan.hpp"

#include <algorithm>
#include <cmath>

namespace breaksim::fragmenter {
namespace detail {

double piece_length(const Quantiles& Q, const ShapeFactors& kf, double V0, double q, double at, double room) {
  auto g = [&](double D) {
    const double s = Q.x(q + at * D);
    return D - kf.at(s) * s * s * s / V0;
  };
  if (g(room) <= 0) return room;
  double lo = 0.0, hi = room;
  for (int it = 0; it < 60 && hi - lo > 1e-9 * room; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<PlannedFragment> plan_pieces(const Quantiles& Q, double q_end, double V0, const ShapeFactors& kf, int max_fragments,
                                         Rng& rng, bool uniform_in_piece, double q_start) {
  std::vector<PlannedFragment> out;
  double q = q_start;
  while (q < q_end * (1 - 1e-12) && static_cast<int>(out.size()) < max_fragments) {
    const double theta = uniform_open01(rng);
    const double room = q_end - q;
    double D = piece_length(Q, kf, V0, q, uniform_in_piece ? 0.5 : theta, room);
    if (static_cast<int>(out.size()) + 1 == max_fragments) D = room;
    out.push_back({D * V0, Q.x(q + theta * D)});
    q += D;
  }
  return out;
}

}  // namespace detail

double ShapeFactors::at(double s) const {
  if (k.empty()) return 0.4;
  const double x = -std::log2(std::max(s, 1e-300)) / step;
  if (!(x > 0)) return k.front();
  const size_t i = static_cast<size_t>(x);
  if (i + 1 >= k.size()) return k.back();
  const double f = x - static_cast<double>(i);
  return k[i] * (1 - f) + k[i + 1] * f;
}

std::vector<PlannedFragment> plan_fragments(const SizeDistribution& target, double L, double V0, double d_min,
                                            const ShapeFactors& kf, int max_fragments, Rng& rng, bool uniform_in_piece,
                                            double q_start) {
  return detail::plan_pieces(detail::Quantiles(target, L, d_min), 1.0 - target.passing(d_min) / 100.0, V0, kf, max_fragments, rng,
                             uniform_in_piece, q_start);
}

}  // namespace breaksim::fragmenter
