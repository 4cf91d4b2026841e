#include <gtest/gtest.h>

#include "core/error.hpp"
#include "scene/materials.hpp"

namespace breaksim::scene {
namespace {

const char* kGood = R"(
name = "x"
gamma = 5.0
sigma2 = 0.638
A = 67.71
b_prime = 0.0294
E_inf = "213.5 J/kg"
d0 = "8.073 mm"
phi = 1.219
emax_ratio = 4.0
alpha = [0.51, 1.07, 1.01, 1.08, 1.01, 1.03, 1.03]
beta = [11.95, 13.87, 8.09, 3.03, 0.53, 0.36, 0.30]
density = "2930 kg/m3"
youngs_modulus = "5.22e10 Pa"
poisson_ratio = 0.25
)";

std::string error_of(const std::string& text) {
  try {
    parse_material(text, "test.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Materials, PresetsLoadByNameWithTable1Values) {
  const auto cu = load_material("copper_ore");
  EXPECT_EQ(cu.name, "copper_ore");
  EXPECT_DOUBLE_EQ(cu.d0, 8.073e-3);
  EXPECT_DOUBLE_EQ(cu.E_inf, 213.5);
  EXPECT_DOUBLE_EQ(cu.beta[6], 0.30);
  const auto ls = load_material("limestone");
  EXPECT_DOUBLE_EQ(ls.d0, 0.1);
  EXPECT_DOUBLE_EQ(ls.density, 2710);
  EXPECT_DOUBLE_EQ(ls.youngs_modulus, 3.5e10);
  EXPECT_EQ(material_presets(), (std::vector<std::string>{"copper_ore", "limestone"}));
}

TEST(Materials, ParsesGoodText) { EXPECT_EQ(error_of(kGood), ""); }

TEST(Materials, ErrorsNameTheKey) {
  std::string t = kGood;
  EXPECT_NE(error_of(t + "colour = 3\n").find("colour: unknown key"), std::string::npos);
  std::string missing = t;
  missing.replace(missing.find("phi = 1.219\n"), 12, "");
  EXPECT_NE(error_of(missing).find("phi: missing"), std::string::npos);
  std::string unit = t;
  unit.replace(unit.find("\"8.073 mm\""), 10, "\"8.073 J/kg\"");
  EXPECT_NE(error_of(unit).find("d0: unit"), std::string::npos);
  std::string range = t;
  range.replace(range.find("A = 67.71"), 9, "A = 167.7");
  EXPECT_NE(error_of(range).find("A: must be in"), std::string::npos);
  std::string arr = t;
  arr.replace(arr.find("0.51, "), 6, "");
  EXPECT_NE(error_of(arr).find("alpha: expected 7"), std::string::npos);
  EXPECT_NE(error_of("name = [").find("test.toml:1"), std::string::npos);
  EXPECT_THROW(load_material("granite"), InputError);
  EXPECT_THROW(load_material("/nonexistent/x.toml"), InputError);
}

}  // namespace
}  // namespace breaksim::scene
