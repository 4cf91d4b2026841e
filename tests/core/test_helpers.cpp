// The small shared helpers of src/core: formatting, list splitting, median, random draws, seed
// derivations, hashes and the assertion macro. Expected values are written out independently
// (by hand or from the reference definitions), not recomputed with the functions under test.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/assert.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/random.hpp"
#include "core/statistics.hpp"
#include "core/text.hpp"

namespace breaksim {
namespace {

TEST(FormatNumber, SignificantDigitsAsOstreamDefaultNotation) {
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.3333333333");
  EXPECT_EQ(format_number(1.0 / 3.0, 6), "0.333333");
  EXPECT_EQ(format_number(445.3), "445.3");
  EXPECT_EQ(format_number(1e-7), "1e-07");
  EXPECT_EQ(format_number(123456789012.0), "1.23456789e+11");
  EXPECT_EQ(format_number(-2.5), "-2.5");
  EXPECT_EQ(format_number(0.0), "0");
}

TEST(SplitList, ItemsKeptAsWritten) {
  EXPECT_EQ(split_list("a", "--x"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(split_list("copper_ore,limestone", "--x"), (std::vector<std::string>{"copper_ore", "limestone"}));
  EXPECT_EQ(split_list(" 1mm, 2 mm", "--x"), (std::vector<std::string>{" 1mm", " 2 mm"}));
}

TEST(SplitList, EmptyListAndEmptyItemsAreRejected) {
  for (const char* bad : {"", "  ", "a,,b", "a,", ",a", "a, ,b", ","}) {
    try {
      split_list(bad, "--materials");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("--materials: ", 0), 0u) << m;
      EXPECT_TRUE(m.find("empty list") != std::string::npos || m.find("empty item") != std::string::npos) << m;
    }
  }
}

TEST(Median, OddEvenAndUnsorted) {
  EXPECT_EQ(median({3.0}), 3.0);
  EXPECT_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(median({-1.0, 10.0}), 4.5);
  EXPECT_EQ(median({2.0, 2.0, 7.0, 2.0, 9.0}), 2.0);
}

TEST(Hash, SplitMix64ReferenceValues) {
  // First outputs of the reference SplitMix64 generator (Steele, Lea, Flood 2014) from state 0
  // and 1: splitmix64(x) is the output after one increment of state x.
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(splitmix64(1), 0x910a2dec89025cc1ULL);
}

TEST(Hash, Fnv1aWithBreaksimsOffsetBasis) {
  // breaksim's Fnv1a starts from 1469598103934665603, not FNV's published offset basis
  // 14695981039346656037 (one digit shorter); the prime is FNV's. Kept as it is: the pinned state
  // hashes and the validation seeds depend on it. Values from a Python transcription of FNV-1a.
  Fnv1a empty;
  EXPECT_EQ(empty.h, 0x14650fb0739d0383ULL);
  Fnv1a a;
  a.add(std::string_view("a"));
  EXPECT_EQ(a.h, 0x44bd8ad473cd9906ULL);
  Fnv1a c;
  c.add(std::string_view("copper_"));
  c.add(std::string_view("ore"));  // bytes fold in sequence: the same as one call
  EXPECT_EQ(c.h, 0xa973288496505a2dULL);
  // add_word folds a whole word in one step: not the same as its eight bytes.
  Fnv1a w, b;
  w.add_word(0x61);
  b.add(static_cast<std::int64_t>(0x61));
  EXPECT_EQ(w.h, a.h);
  EXPECT_NE(b.h, a.h);
}

TEST(Random, UniformOpen01NeverHitsTheEnds) {
  // mt19937_64's 10000th output from the default seed is fixed by the C++ standard.
  Rng r;
  r.discard(9999);
  EXPECT_EQ(r(), 9981545732273789042ULL);
  Rng rng(7);
  double lo = 1, hi = 0, sum = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double u = uniform_open01(rng);
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 1 - 1e-3);
  EXPECT_NEAR(sum / n, 0.5, 0.005);  // sd of the mean: 0.29 / sqrt(n) = 0.0009
}

TEST(Random, SeedRecipesAsCommitted) {
  // Each recipe written out by hand (see core/random.hpp): changing one changes committed results.
  EXPECT_EQ(derive_seed(1, 3), 0x86d6fd953217ae03ULL);    // splitmix64(splitmix64(1) ^ 3)
  EXPECT_EQ(fragment_seed(7, 4), 0x58bdb84ef12320efULL);  // splitmix64(7 ^ 0x5bd1e995 * 5)
  EXPECT_EQ(impact_direction_seed(0), 0x9e3779b97f4a7c15ULL);
  EXPECT_EQ(impact_direction_seed(0x9e3779b97f4a7c15ULL), 0u);
  EXPECT_EQ(repeated_impact_seed(2, 5), 2u * 7919u + 5u);
  EXPECT_EQ(validation_case_seed(1, 2, 0xff), (1000003ULL + 2) ^ 0xffULL);
}

TEST(Random, DerivedSeedsAreDistinct) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 50; ++s) {
    for (std::uint64_t i = 0; i < 50; ++i) seen.insert(derive_seed(s, i));
  }
  EXPECT_EQ(seen.size(), 2500u);
}

TEST(Assert, OnUnlessNdebug) {
#if BREAKSIM_ASSERTIONS
  EXPECT_DEATH(BREAKSIM_ASSERT(1 + 1 == 3), "assertion '1 \\+ 1 == 3' failed");
  int evaluated = 0;
  BREAKSIM_ASSERT(++evaluated == 1);
  EXPECT_EQ(evaluated, 1);
#else
  int evaluated = 0;
  BREAKSIM_ASSERT(++evaluated == 1);  // compiled, not evaluated
  EXPECT_EQ(evaluated, 0);
#endif
}

}  // namespace
}  // namespace breaksim
