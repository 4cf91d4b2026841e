#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/units.hpp"

namespace breaksim {
TEST(Units, SuffixesToSI) {
  EXPECT_DOUBLE_EQ(parse_quantity("5.47mm", Dimension::Length, "x"), 5.47e-3);
  EXPECT_DOUBLE_EQ(parse_quantity(" 5.47 mm ", Dimension::Length, "x"), 5.47e-3);
  EXPECT_DOUBLE_EQ(parse_quantity("250um", Dimension::Length, "x"), 250e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("0.1", Dimension::Length, "x"), 0.1);
  EXPECT_DOUBLE_EQ(parse_quantity("445.3J/kg", Dimension::SpecificEnergy, "x"), 445.3);
  EXPECT_DOUBLE_EQ(parse_quantity("2.93 g/cm3", Dimension::Density, "x"), 2930);
  EXPECT_DOUBLE_EQ(parse_quantity("52.2GPa", Dimension::Pressure, "x"), 52.2e9);
  EXPECT_DOUBLE_EQ(parse_quantity("0.1ms", Dimension::Time, "x"), 1e-4);
}
TEST(Units, RejectsBadInput) {
  EXPECT_THROW(parse_quantity("abc", Dimension::Length, "x"), InputError);
  EXPECT_THROW(parse_quantity("5 J/kg", Dimension::Length, "x"), InputError);
  EXPECT_THROW(parse_quantity("5 mm", Dimension::Dimensionless, "x"), InputError);
  EXPECT_THROW(parse_quantity("inf", Dimension::Length, "x"), InputError);
  EXPECT_THROW(parse_quantity_list("1,,2", Dimension::SpecificEnergy, "x"), InputError);
  EXPECT_THROW(parse_quantity_list("", Dimension::SpecificEnergy, "x"), InputError);
  try {
    parse_quantity("5 kg", Dimension::Length, "--size");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--size"), std::string::npos);
  }
  const auto v = parse_quantity_list("100,445.3J/kg,0.9kJ/kg", Dimension::SpecificEnergy, "x");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v[2], 900);
}
}  // namespace breaksim
