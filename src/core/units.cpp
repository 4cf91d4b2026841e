#include "core/units.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <utility>

#include "core/error.hpp"
#include "core/text.hpp"

namespace breaksim {
namespace {

struct Suffix {
  std::string_view text;
  double factor;  // multiply by this to get SI
};

std::vector<Suffix> suffixes(Dimension d) {
  switch (d) {
    case Dimension::Length: return {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}};
    case Dimension::SpecificEnergy: return {{"J/kg", 1.0}, {"kJ/kg", 1e3}};
    case Dimension::Density: return {{"kg/m3", 1.0}, {"kg/m^3", 1.0}, {"g/cm3", 1e3}, {"g/cm^3", 1e3}};
    case Dimension::Pressure: return {{"Pa", 1.0}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}, {"N/m2", 1.0}, {"N/m^2", 1.0}};
    case Dimension::Time: return {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}};
    case Dimension::Velocity: return {{"m/s", 1.0}, {"mm/s", 1e-3}};
    case Dimension::Acceleration: return {{"m/s2", 1.0}, {"m/s^2", 1.0}};
    case Dimension::Dimensionless: return {};
  }
  return {};
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

std::string si_unit(Dimension d) {
  auto s = suffixes(d);
  return s.empty() ? std::string("1") : std::string(s.front().text);
}

double parse_quantity(std::string_view text, Dimension d, std::string_view what) {
  const std::string_view t = trim(text);
  double value = 0.0;
  const char* begin = t.data();
  const char* end = t.data() + t.size();
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr == begin) {
    throw InputError(std::string(what) + ": '" + std::string(text) + "' is not a number");
  }
  if (!std::isfinite(value)) {
    throw InputError(std::string(what) + ": '" + std::string(text) + "' is not finite");
  }
  const std::string_view unit = trim(std::string_view(ptr, static_cast<size_t>(end - ptr)));
  if (unit.empty()) return value;
  for (const Suffix& s : suffixes(d)) {
    if (s.text == unit) return value * s.factor;
  }
  std::string accepted;
  for (const Suffix& s : suffixes(d)) accepted += (accepted.empty() ? "" : ", ") + std::string(s.text);
  throw InputError(std::string(what) + ": unit '" + std::string(unit) + "' is wrong here" +
                   (accepted.empty() ? " (dimensionless)" : " (expected one of " + accepted + ")"));
}

std::vector<double> parse_quantity_list(std::string_view text, Dimension d, std::string_view what) {
  std::vector<double> out;
  for (const std::string& item : split_list(text, what)) out.push_back(parse_quantity(item, d, what));
  return out;
}

}  // namespace breaksim
