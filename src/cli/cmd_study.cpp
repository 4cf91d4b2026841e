#include "cli/cmd_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/drop_report.hpp"
#include "cli/validation.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "report/plot.hpp"
#include "scene/materials.hpp"

namespace breaksim::cli {
namespace {

struct StudyOptions {
  std::string materials = "copper_ore,limestone", out = "results/study";
  int particles = 16, energy_count = 6;
  long long seed = 1;
};

struct Config {
  std::string name;
  sim::SimSettings settings;
  int threads = 2;
};

struct Errors {
  double wall = 0;
  double breakage_deviation = 0;  // mean |fraction - model| / half-width of the 95 % interval
  double t10_error = 0;           // max |t10 - model t10| (points)
  double psd_gap = 0;             // max PSD gap (points)
  double rebound = 0;             // mean rebound energy ratio of unbroken particles
  double rebound_error = 0;       // |rebound - reference rebound|
  double mass_error = 0;
  double normalised = 0;          // max of each error over its target
};

Errors evaluate(const StudyOptions& o, const std::vector<model::Material>& mats, const Config& c) {
  Errors e;
  scene::DropScene base = scene::default_drop_scene();
  base.spec.seed = static_cast<std::uint64_t>(o.seed);
  base.spec.stop_after_first_impact = true;
  base.spec.settings = c.settings;
  const auto t0 = std::chrono::steady_clock::now();
  int rows = 0, rebound_rows = 0;
  std::vector<scene::DropScene> bases;
  std::vector<std::vector<double>> energies;
  for (const model::Material& m : mats) {
    bases.push_back(base);
    bases.back().spec.material = m;
    energies.push_back(validation_energies(m, base.spec.size, o.energy_count));
  }
  for (const MaterialResult& r : run_validations(bases, energies, o.particles, c.threads, {})) {
    for (const EnergyRow& row : r.rows) {
      const double half = 0.5 * (row.ci95_high - row.ci95_low);
      e.breakage_deviation += half > 0 ? std::abs(row.fraction_broken - row.model_P0_absorbed) / half : 0.0;
      ++rows;
      if (row.broken > 0) {
        e.t10_error = std::max(e.t10_error, std::abs(row.t10 - row.model_t10));
        e.psd_gap = std::max(e.psd_gap, row.max_psd_error_points);
      }
      if (row.broken < row.particles) {
        e.rebound += row.rebound_energy_ratio;
        ++rebound_rows;
      }
      e.mass_error = std::max(e.mass_error, row.mass_error_relative);
    }
  }
  e.breakage_deviation /= std::max(1, rows);
  e.rebound /= std::max(1, rebound_rows);
  e.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

int run(const StudyOptions& o) {
  if (o.particles < 1 || o.energy_count < 1) throw InputError("--particles and --energy-count must be at least 1");
  std::vector<model::Material> mats;
  std::stringstream ss(o.materials);
  for (std::string item; std::getline(ss, item, ',');) mats.push_back(scene::load_material(item));
  StagedDir out(o.out);

  const sim::SimSettings d;
  std::vector<Config> grid;
  grid.push_back({"default", d, 2});
  auto vary = [&](const std::string& name, auto set) {
    Config c{name, d, 2};
    set(c.settings);
    grid.push_back(c);
  };
  for (double f : {0.005, 0.02, 0.05}) vary("max_motion_fraction=" + std::to_string(f).substr(0, 5), [f](sim::SimSettings& s) { s.max_motion_fraction = f; });
  vary("d_min=0.5mm", [](sim::SimSettings& s) { s.d_min = 0.5e-3; });
  for (int v : {16, 24}) vary("max_hull_vertices=" + std::to_string(v), [v](sim::SimSettings& s) { s.max_hull_vertices = v; });
  for (int it : {20, 50}) vary("solver_iterations=" + std::to_string(it), [it](sim::SimSettings& s) { s.solver_iterations = it; });
  grid.push_back({"threads=1", d, 1});

  // Reference for the rebound: ten times smaller steps.
  Config ref{"reference (steps / 10)", d, 2};
  ref.settings.max_motion_fraction /= 10;
  ref.settings.max_time_step /= 10;
  std::cerr << "study: reference run (steps / 10)\n";
  const Errors eref = evaluate(o, mats, ref);

  std::vector<Errors> res;
  for (const Config& c : grid) {
    std::cerr << "study: " << c.name << "\n";
    Errors e = evaluate(o, mats, c);
    e.rebound_error = std::abs(e.rebound - eref.rebound);
    e.normalised = std::max({e.breakage_deviation / 1.0, e.t10_error / 0.5, e.psd_gap / 2.0, e.rebound_error / 0.01});
    res.push_back(e);
  }
  std::ostringstream csv;
  csv << std::setprecision(6)
      << "config,threads,wall_seconds,breakage_deviation_in_ci_halfwidths,t10_error_points,max_psd_gap_points,"
         "rebound_energy_ratio,rebound_error,mass_error_relative,normalised_error\n";
  nlohmann::ordered_json j;
  j["reference_rebound_energy_ratio"] = eref.rebound;
  j["reference_wall_seconds"] = eref.wall;
  std::vector<double> cost, err;
  for (size_t k = 0; k < grid.size(); ++k) {
    const Errors& e = res[k];
    csv << '"' << grid[k].name << "\"," << grid[k].threads << "," << e.wall << "," << e.breakage_deviation << "," << e.t10_error
        << "," << e.psd_gap << "," << e.rebound << "," << e.rebound_error << "," << e.mass_error << "," << e.normalised << "\n";
    j["configs"].push_back({{"config", grid[k].name}, {"threads", grid[k].threads}, {"wall_seconds", e.wall},
                            {"breakage_deviation", e.breakage_deviation}, {"t10_error_points", e.t10_error},
                            {"max_psd_gap_points", e.psd_gap}, {"rebound_energy_ratio", e.rebound},
                            {"rebound_error", e.rebound_error}, {"mass_error_relative", e.mass_error},
                            {"normalised_error", e.normalised}});
    if (grid[k].threads == 2) {
      cost.push_back(e.wall);
      err.push_back(std::max(e.normalised, 1e-3));
    }
  }
  const auto front = report::pareto_front(cost, err);
  for (size_t i : front) j["pareto_front"].push_back(grid[i].name);
  write_file_atomic(out.file("study.csv"), csv.str());
  write_file_atomic(out.file("study.json"), j.dump(2) + "\n");
  report::Chart c;
  c.title = "speed against error (" + std::to_string(o.particles) + " particles x " + std::to_string(o.energy_count) + " energies x " + std::to_string(mats.size()) + " materials)";
  c.x_label = "wall time (s, 2 threads)";
  c.y_label = "normalised error (1 = at target)";
  c.log_y = true;
  report::Series all{"settings", cost, err, {}, {}, report::Series::Points, 0};
  report::Series pf{"Pareto front", {}, {}, {}, {}, report::Series::LinePoints, 3};
  for (size_t i : front) {
    pf.x.push_back(cost[i]);
    pf.y.push_back(err[i]);
  }
  c.series = {all, pf};
  report::write_png(c, out.file("study.png").string());
  out.commit();
  std::cerr << "study: results in " << o.out << "\n";
  return 0;
}

}  // namespace

void add_study_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* c = app.add_subcommand("study", "Speed against error over a grid of settings (reduced validation)");
  c->add_option("--materials", o->materials, "Comma-separated materials")->capture_default_str();
  c->add_option("--particles", o->particles, "Particles per energy")->capture_default_str();
  c->add_option("--energy-count", o->energy_count, "Energies per material")->capture_default_str();
  c->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  c->add_option("--out", o->out, "Output folder")->capture_default_str();
  c->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace breaksim::cli
