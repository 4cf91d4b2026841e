#pragma once
/// \file Summary statistics of samples.
#include <vector>

namespace breaksim {

/// Median of `v` (the mean of the two middle values for an even count). Requires a non-empty
/// sample without NaN.
double median(std::vector<double> v);

}  // namespace breaksim
