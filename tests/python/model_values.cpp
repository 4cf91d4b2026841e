// Prints the C++ model's values at a grid of points as hexadecimal floats (exact), one
// "name material size x value" line each, for the Python API's bit-for-bit test.
#include <cstdio>
#include <string>

#include "model/tavares.hpp"
#include "scene/materials.hpp"

using namespace breaksim;

int main() {
  const double sizes[] = {1e-3, 5.47e-3, 2e-2};
  const double energies[] = {1.0, 50.0, 445.3, 900.0};
  const double probs[] = {0.001, 0.1, 0.5, 0.9, 0.9999};
  for (const char* name : {"copper_ore", "limestone"}) {
    const model::Material m = scene::load_material(name);
    auto out = [&](const char* what, double L, double x, double v) { std::printf("%s %s %a %a %a\n", what, name, L, x, v); };
    for (double L : sizes) {
      out("e50", L, 0, model::e50(m, L));
      out("emax", L, 0, model::emax(m, L));
      for (double E : energies) {
        if (!(E < model::emax(m, L))) continue;
        out("p0", L, E, model::breakage_probability(m, L, E));
        out("e50b_exact", L, E, model::e50b(m, L, E, model::E50bReading::Exact));
        out("e50b_literal", L, E, model::e50b(m, L, E, model::E50bReading::LiteralEq7));
        out("t10_exact", L, E, model::t10(m, L, E, model::E50bReading::Exact));
        out("t10_literal", L, E, model::t10(m, L, E, model::E50bReading::LiteralEq7));
      }
      for (double P : probs) out("inverse", L, P, model::energy_at_probability(m, L, P));
    }
    for (double t : {1.0, 10.0, 30.0, 60.0}) {
      const auto v = model::tn_all(m, t);
      for (size_t i = 0; i < v.size(); ++i) out(("tn" + std::to_string(i)).c_str(), 0, t, v[i]);
      const SizeDistribution d = model::progeny_distribution(m, 5.47e-3, t);
      for (double x : {1e-5, 2.5e-4, 1e-3, 5e-3})
        out(("progeny" + std::to_string(static_cast<int>(t))).c_str(), 5.47e-3, x, d.passing(x));
    }
    for (double r : {0.0, 0.3, 0.9, 1.0}) out("damage", m.gamma, r, model::damage(m.gamma, r));
  }
  return 0;
}
