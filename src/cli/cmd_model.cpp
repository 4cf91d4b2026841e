#include "cli/cmd_model.hpp"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/size_distribution.hpp"
#include "core/text.hpp"
#include "core/units.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"

namespace breaksim::cli {
namespace {

struct ModelOptions {
  std::string material = "copper_ore";
  std::string size = "5.47mm";
  std::string energies, probabilities, energy;
  std::string format = "csv";
  std::string e50b = "exact";
  std::string progeny = "beta";
  bool psd = false;
};

int run_model(const ModelOptions& o) {
  const model::Material mat = scene::load_material(o.material);
  const double L = parse_quantity(o.size, Dimension::Length, "--size");
  if (!(L > 0)) throw InputError("--size: must be positive");
  // Both checked against the name tables by the options.
  const auto reading = enum_from_name(model::kE50bReadingNames, o.e50b).value_or(model::E50bReading::Exact);
  const auto progeny = enum_from_name(model::kProgenyModelNames, o.progeny).value_or(model::ProgenyModel::IncompleteBeta);
  const double Emax = model::emax(mat, L);
  auto check_energy = [&](double E, const char* what) {
    if (E < 0) throw InputError(std::string(what) + ": energy " + format_number(E) + " J/kg is negative");
    if (E >= Emax) {
      throw InputError(std::string(what) + ": energy " + format_number(E) + " J/kg is not below Emax = " + format_number(Emax) +
                       " J/kg for " + mat.name + " at this size");
    }
  };

  if (o.psd) {
    if (o.energy.empty()) throw InputError("--psd needs --energy E");
    const double E = parse_quantity(o.energy, Dimension::SpecificEnergy, "--energy");
    check_energy(E, "--energy");
    if (!(E > 0)) throw InputError("--energy: must be positive for a progeny distribution");
    const double t = model::t10(mat, L, E, reading);
    const SizeDistribution d = model::progeny_distribution(mat, L, t, progeny);
    const auto sieves = sqrt2_sieve_series(L, L / 100.0);
    if (o.format == "json") {
      nlohmann::ordered_json j;
      j["material"] = mat.name;
      j["size_m"] = L;
      j["energy_J_per_kg"] = E;
      j["t10"] = t;
      for (double s : sieves) j["psd"].push_back({{"size_m", s}, {"passing_percent", d.passing(s)}});
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << "size_m,passing_percent\n";
      for (double s : sieves) std::cout << format_number(s) << "," << format_number(d.passing(s)) << "\n";
    }
    return 0;
  }

  std::vector<double> Es;
  if (!o.energies.empty() && !o.probabilities.empty()) throw InputError("give --energies or --probabilities, not both");
  if (!o.probabilities.empty()) {
    for (double P : parse_quantity_list(o.probabilities, Dimension::Dimensionless, "--probabilities")) {
      if (!(P > 0 && P < 1)) throw InputError("--probabilities: " + format_number(P) + " is outside (0, 1)");
      Es.push_back(model::energy_at_probability(mat, L, P));
    }
  } else {
    const std::string list = o.energies.empty() ? "100,445.3,900" : o.energies;
    Es = parse_quantity_list(list, Dimension::SpecificEnergy, "--energies");
    for (double E : Es) check_energy(E, "--energies");
  }

  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  if (o.format == "csv") std::cout << "energy_J_per_kg,P0,E50b_J_per_kg,t10,t1.2,t1.5,t2,t4,t25,t50,t75\n";
  for (double E : Es) {
    const double P = model::breakage_probability(mat, L, E);
    const double eb = E > 0 ? model::e50b(mat, L, E, reading) : 0.0;
    const double t = model::t10(mat, L, E, reading);
    const auto tn = model::tn_all(mat, t);
    if (o.format == "csv") {
      std::cout << format_number(E) << "," << format_number(P) << "," << format_number(eb) << "," << format_number(t);
      for (double v : tn) std::cout << "," << format_number(v);
      std::cout << "\n";
    } else {
      nlohmann::ordered_json r = {
          {"energy_J_per_kg", E}, {"P0", P}, {"E50b_J_per_kg", eb}, {"t10", t}, {"E50_J_per_kg", model::e50(mat, L)},
          {"Emax_J_per_kg", Emax}};
      const char* names[] = {"t1.2", "t1.5", "t2", "t4", "t25", "t50", "t75"};
      for (size_t i = 0; i < tn.size(); ++i) r[names[i]] = tn[i];
      rows.push_back(r);
    }
  }
  if (o.format == "json") {
    nlohmann::ordered_json j = {
        {"material", mat.name},   {"size_m", L}, {"E50_J_per_kg", model::e50(mat, L)}, {"Emax_J_per_kg", Emax},
        {"e50b_reading", o.e50b}, {"rows", rows}};
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

void add_model_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ModelOptions>();
  CLI::App* c = app.add_subcommand("model", "Print the Tavares model's predictions for a material and size");
  c->add_option("--material", o->material, "Preset name or path to a material .toml")->capture_default_str();
  c->add_option("--size", o->size, "Particle size L (unit suffix mm, m, um; bare number = m)")->capture_default_str();
  c->add_option("--energies", o->energies, "Comma-separated specific energies (J/kg)");
  c->add_option("--probabilities", o->probabilities, "Comma-separated breakage probabilities in (0,1)");
  c->add_option("--format", o->format, "Output format")->check(CLI::IsMember({"csv", "json"}))->capture_default_str();
  c->add_option("--e50b", o->e50b, "E50b reading: exact (default) or literal eq. 7")
      ->check(CLI::IsMember(enum_names(model::kE50bReadingNames)))
      ->capture_default_str();
  c->add_option("--progeny", o->progeny, "Progeny distribution: beta (eq. 9) or gaudin (eq. 8)")
      ->check(CLI::IsMember(enum_names(model::kProgenyModelNames)))
      ->capture_default_str();
  c->add_flag("--psd", o->psd, "Print the cumulative progeny distribution at --energy on a sqrt(2) series L..L/100");
  c->add_option("--energy", o->energy, "Specific energy for --psd (J/kg)");
  c->callback([o, &exit_code] { exit_code = run_model(*o); });
}

}  // namespace breaksim::cli
