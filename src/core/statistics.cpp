#include "core/statistics.hpp"

#include <algorithm>

#include "core/assert.hpp"

namespace breaksim {

double median(std::vector<double> v) {
  BREAKSIM_ASSERT(!v.empty());
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace breaksim
