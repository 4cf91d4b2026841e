#include "scene/materials.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "core/error.hpp"
#include "scene/internal/toml_reader.hpp"

namespace breaksim::scene {
namespace fs = std::filesystem;

std::string assets_dir() {
  if (const char* env = std::getenv("BREAKSIM_ASSETS"); env && *env) return env;
  return BREAKSIM_ASSETS_DIR;
}

std::vector<std::string> material_presets() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(assets_dir()) / "materials", ec)) {
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

// Plausible ranges beyond model::validate's signs: a value outside them is a typo or a unit
// slip, and extreme values (sigma2 = 1e300) only produce NaN deep inside a run.
void check_material_ranges(const model::Material& m, const std::string& where) {
  auto range = [&](const char* key, double v, double lo, double hi, const char* unit) {
    if (!(v >= lo && v <= hi)) {
      std::ostringstream msg;
      msg << where << ": " << key << ": " << v << " is outside the accepted range [" << lo << ", " << hi << "]" << unit;
      throw InputError(msg.str());
    }
  };
  const std::string& n = m.name;
  if (n.empty() || n.size() > 64) throw InputError(where + ": name: must have 1 to 64 characters");
  for (char ch : n) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f || ch == '/' || ch == '\\') {
      throw InputError(where + ": name: '" + n + "' may not contain '/', '\\' or control characters");
    }
  }
  if (n[0] == '.' || n[0] == ' ') throw InputError(where + ": name: '" + n + "' may not start with '.' or a space");
  range("gamma", m.gamma, 1e-3, 100, "");
  range("sigma2", m.sigma2, 1e-4, 10, "");
  range("b_prime", m.b_prime, 1e-6, 100, "");
  range("E_inf", m.E_inf, 1e-6, 1e7, " J/kg");
  range("d0", m.d0, 1e-6, 10, " m");
  range("phi", m.phi, -10, 10, "");
  range("emax_ratio", m.emax_ratio, 1 + 1e-9, 1e6, "");
  range("density", m.density, 10, 1e5, " kg/m^3");
  range("youngs_modulus", m.youngs_modulus, 1e3, 1e13, " Pa");
  for (size_t i = 0; i < m.alpha.size(); ++i) {
    range("alpha", m.alpha[i], 1e-6, 1e4, "");
    range("beta", m.beta[i], 1e-6, 1e4, "");
  }
}

model::Material read_material(const toml::table& t, const std::string& where) {
  TomlReader r(t, where);
  model::Material m;
  m.name = r.string("name");
  m.gamma = r.number("gamma");
  m.sigma2 = r.number("sigma2");
  m.A = r.number("A");
  m.b_prime = r.number("b_prime");
  m.E_inf = r.quantity("E_inf", Dimension::SpecificEnergy);
  m.d0 = r.quantity("d0", Dimension::Length);
  m.phi = r.number("phi");
  m.emax_ratio = r.number("emax_ratio");
  const auto a = r.number_array("alpha", 7), b = r.number_array("beta", 7);
  std::copy(a.begin(), a.end(), m.alpha.begin());
  std::copy(b.begin(), b.end(), m.beta.begin());
  m.density = r.quantity("density", Dimension::Density);
  m.youngs_modulus = r.quantity("youngs_modulus", Dimension::Pressure);
  m.poisson_ratio = r.number("poisson_ratio");
  r.reject_unknown();
  check_material(m, where);
  return m;
}
}  // namespace

void check_material(const model::Material& m, const std::string& where) {
  if (auto err = model::validate(m); !err.empty()) throw InputError(where + ": " + err);
  check_material_ranges(m, where);
}

model::Material parse_material(const std::string& text, const std::string& where) {
  if (text.size() > kMaxTomlFileBytes) throw InputError(where + ": text too large");
  try {
    return read_material(toml::parse(text, where), where);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << where << ":" << e.source().begin.line << ": " << e.description();
    throw InputError(msg.str());
  }
}

model::Material load_material(const std::string& name_or_path) {
  fs::path p(name_or_path);
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || p.extension() == ".toml";
  if (!looks_like_path) {
    p = fs::path(assets_dir()) / "materials" / (name_or_path + ".toml");
    if (!fs::exists(p)) {
      std::string list;
      for (const auto& n : material_presets()) list += (list.empty() ? "" : ", ") + n;
      throw InputError("unknown material '" + name_or_path + "' (presets: " + list + "; or give a path to a .toml file)");
    }
  }
  return read_material(parse_toml_file(p.string()), p.string());
}

}  // namespace breaksim::scene
