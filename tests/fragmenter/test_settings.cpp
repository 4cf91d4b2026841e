// The fragmenter owns its settings: one field table (names, units, ranges, output keys) that
// covers every member of FragmenterSettings, checked at fragment()'s entry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "fragmenter/fragmenter.hpp"
#include "fragmenter/settings.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"

namespace breaksim::fragmenter {
namespace {

template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Offset and size of a field's member in FragmenterSettings.
std::pair<std::size_t, std::size_t> extent(const FragmenterField& f) {
  static const FragmenterSettings s;
  const char* base = reinterpret_cast<const char*>(&s);
  return std::visit(
      [&](auto m) {
        return std::pair<std::size_t, std::size_t>(static_cast<std::size_t>(reinterpret_cast<const char*>(&(s.*m)) - base),
                                                   sizeof(s.*m));
      },
      f.member);
}

TEST(FragmenterSettingsTable, EveryMemberOnceWithItsKeysAndDoc) {
  std::set<std::string> names, keys;
  std::vector<int> owner(sizeof(FragmenterSettings), -1);
  int i = 0;
  std::size_t covered = 0;
  for (const FragmenterField& f : fragmenter_fields()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_TRUE(keys.insert(f.json_key).second) << f.json_key;
    EXPECT_EQ(find_fragmenter_field(f.name), &f);
    EXPECT_NE(std::string(f.doc), "") << f.name;
    if (!std::holds_alternative<bool FragmenterSettings::*>(f.member)) {
      EXPECT_NE(std::string(f.range), "") << f.name;
    }
    const auto [off, size] = extent(f);
    for (std::size_t b = off; b < off + size; ++b) {
      EXPECT_EQ(owner[b], -1) << f.name << " overlaps another row's member";
      owner[b] = i;
    }
    covered += size;
    ++i;
  }
  // 24 members: 11 reals, 11 integers, 2 flags (a new member needs a row: settings.cpp's
  // static_assert on the struct's size fails until then).
  EXPECT_EQ(names.size(), 24u);
  EXPECT_EQ(covered, 11 * sizeof(double) + 11 * sizeof(int) + 2 * sizeof(bool));
  EXPECT_EQ(find_fragmenter_field("no_such_setting"), nullptr);
  EXPECT_EQ(std::string(find_fragmenter_field("d_min")->json_key), "d_min_m");
  EXPECT_EQ(find_fragmenter_field("d_min")->dimension, Dimension::Length);
  const FragmenterSettings d;
  EXPECT_EQ(std::get<double>(fragmenter_value(d, *find_fragmenter_field("shape_factor"))), 0.4);
  EXPECT_EQ(std::get<int>(fragmenter_value(d, *find_fragmenter_field("max_cells"))), 4000);
  EXPECT_EQ(std::get<bool>(fragmenter_value(d, *find_fragmenter_field("uniform_in_piece"))), true);
}

TEST(FragmenterSettingsTable, DefaultsPassAndEveryBoundIsEnforcedWithTheFieldsName) {
  EXPECT_NO_THROW(validate_settings(FragmenterSettings{}, "test"));
  for (const FragmenterField& f : fragmenter_fields()) {
    const std::string name = std::string("where: fragmenter.") + f.name + ": ";
    auto message = [&](const FragmenterSettings& s) {
      return input_error([&] { validate_settings(s, "where", "fragmenter."); });
    };
    if (const auto* m = std::get_if<double FragmenterSettings::*>(&f.member)) {
      FragmenterSettings s;
      s.** m = std::numeric_limits<double>::quiet_NaN();
      EXPECT_EQ(message(s), name + "must be finite");
      s.** m = std::numeric_limits<double>::infinity();
      EXPECT_EQ(message(s), name + "must be finite");
      s = FragmenterSettings{};
      s.** m = f.lo_open ? f.lo : f.lo - 1e-3 * std::max(1.0, std::abs(f.lo));  // just outside the lower bound
      EXPECT_EQ(message(s), name + f.range) << f.name;
      s.** m = f.lo_open ? std::nextafter(f.lo, 1e308) : f.lo;  // just inside it
      EXPECT_EQ(message(s), "") << f.name;
      if (f.hi < 1e300) {
        s.** m = f.hi_open ? f.hi : f.hi + 1e-3 * std::max(1.0, std::abs(f.hi));
        EXPECT_EQ(message(s), name + f.range) << f.name;
      }
    } else if (const auto* im = std::get_if<int FragmenterSettings::*>(&f.member)) {
      FragmenterSettings s;
      s.** im = static_cast<int>(f.lo) - 1;
      EXPECT_EQ(message(s), name + f.range) << f.name;
      s.** im = static_cast<int>(f.lo);
      EXPECT_EQ(message(s), "") << f.name;
      if (f.hi < std::numeric_limits<int>::max()) {
        s.** im = static_cast<int>(f.hi) + 1;
        EXPECT_EQ(message(s), name + f.range) << f.name;
      }
    }
  }
}

TEST(FragmenterSettingsTable, FragmentChecksItsSettingsAtItsEntry) {
  const model::Material m = scene::load_material("copper_ore");
  const double L = 5.47e-3;
  const FragmentRequest rq{scaled_to_sieve_size(scene::load_shape("cube").shape, L), m.density,
                           model::progeny_distribution(m, L, 10.0), std::nullopt, 1};
  FragmenterSettings s;
  s.max_cells = 1;
  EXPECT_EQ(input_error([&] { fragment(rq, s); }), "fragmenter: max_cells: must be in [2, 200000]");
  s = FragmenterSettings{};
  s.learn_shape = true;  // checked before a calibration would run on the settings
  s.calibration_seeds = 0;
  EXPECT_EQ(input_error([&] { fragment(rq, s); }), "fragmenter: calibration_seeds: must be in [1, 1000]");
  s = FragmenterSettings{};
  s.cap_min_size = std::numeric_limits<double>::infinity();
  EXPECT_EQ(input_error([&] { fragment(rq, s); }), "fragmenter: cap_min_size: must be finite");
}

}  // namespace
}  // namespace breaksim::fragmenter
