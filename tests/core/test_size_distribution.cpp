#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/size_distribution.hpp"

namespace breaksim {

TEST(SizeDistribution, InterpolatesMonotoneAndInverts) {
  SizeDistribution d({1e-4, 1e-3, 2e-3, 4e-3, 1e-2}, {1, 10, 30, 60, 100});
  EXPECT_DOUBLE_EQ(d.passing(1e-2), 100);
  EXPECT_DOUBLE_EQ(d.passing(1), 100);
  EXPECT_NEAR(d.passing(2e-3), 30, 1e-9);
  EXPECT_EQ(d.passing(0), 0);
  double prev = 0;
  for (double x = 1e-6; x < 2e-2; x *= 1.01) {
    EXPECT_GE(d.passing(x), prev);
    prev = d.passing(x);
  }
  EXPECT_NEAR(d.tail_exponent(), 1.0, 1e-12);
  EXPECT_NEAR(d.passing(1e-5), 0.1, 1e-12);
  for (double p : {0.01, 5.0, 45.0, 99.0}) EXPECT_NEAR(d.passing(d.size_at(p)), p, 1e-9 * p);
}

TEST(SizeDistribution, RejectsNonMonotoneTables) {
  EXPECT_THROW(SizeDistribution({1e-3, 2e-3, 3e-3}, {10, 5, 100}), InputError);
  EXPECT_THROW(SizeDistribution({1e-3, 1e-3, 3e-3}, {1, 5, 100}), InputError);
  EXPECT_THROW(SizeDistribution({1e-3, 2e-3}, {10, 90}), InputError);
  EXPECT_THROW(SizeDistribution({1e-3, 2e-3}, {0, 100}), InputError);
}

TEST(SizeDistribution, SieveSeriesAndPassing) {
  const auto s = sqrt2_sieve_series(5.47e-3, 5.47e-5);
  ASSERT_EQ(s.size(), 14u);  // 5.47/sqrt2^13 = 0.0604 mm >= 0.0547 > sqrt2^14
  EXPECT_DOUBLE_EQ(s.front(), 5.47e-3);
  const auto p = passing_of({1e-3, 2e-3, 3e-3}, {0.5e-3, 1.5e-3, 2.5e-3}, {1, 1, 2});
  EXPECT_DOUBLE_EQ(p[0], 25);
  EXPECT_DOUBLE_EQ(p[1], 50);
  EXPECT_DOUBLE_EQ(p[2], 100);
}

}  // namespace breaksim
