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
#include "cli/cli_common.hpp"
#include "core/output_dir.hpp"
#include "report/plot.hpp"
#include "core/size_distribution.hpp"
#include "core/text.hpp"
#include "core/units.hpp"
#include "scene/materials.hpp"
#include "sim/drop.hpp"

namespace breaksim::cli {
namespace {

struct StudyOptions {
  std::string materials = "copper_ore,limestone", out = "results/study";
  int particles = 16, energy_count = 6;
  long long seed = 1;
  bool force = false;
  bool followup = false;
  std::string after = "2 ms";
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

int run_followup_study(const StudyOptions& o, const std::vector<model::Material>& mats);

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
  for (const std::string& item : split_list(o.materials, "--materials")) mats.push_back(scene::load_material(item));
  if (o.followup) return run_followup_study(o, mats);
  StagedDir out(o.out, "study", o.force);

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

// ---------------------------------------------------------------- follow-up mode
// Drops at P0 = 50 % of each material followed for `after` past the first impact (with
// re-breakage), each setting against a reference with a ten times smaller step bound.

// Tolerances of the follow-up against the reference (see the README, "Accuracy of the
// follow-up"): a setting is within them when every normalised error is <= 1.
// Counts and energies are pooled over the materials; the distribution gap is the largest.
constexpr double kTolPsdPoints = 2.0;        // final progeny distribution (fragments + fines)
constexpr double kTolSecondaryEvents = 0.15; // number of secondary events, relative
constexpr double kTolSecondaryEnergy = 0.10; // their total energy, relative
constexpr double kTolRebreaks = 0.25;        // re-breakages, relative to max(reference, 4)
constexpr double kTolKinetic = 0.05;         // kinetic energy at the end, relative
constexpr double kTolCreated = 1e-3;         // energy created / impact energy (the hard cases' solver bound)

struct FollowStats {
  std::vector<double> sieves, passing;  // final progeny, fragments + fines (m, %)
  int secondary_events = 0;             // events after each lane's first
  double secondary_energy = 0;          // J
  int rebreaks = 0;                     // breakages after each lane's first event
  double kinetic_end = 0, impact = 0, created = 0;  // J
  double mass_error = 0, wall = 0, cpu = 0;
  std::uint64_t steps = 0;
  int broken_first = 0;                 // particles broken at their first impact
};

struct FollowConfig {
  std::string name;
  sim::SimSettings settings;
};

std::vector<FollowStats> run_followup(const StudyOptions& o, const std::vector<model::Material>& mats,
                                      const sim::SimSettings& settings, double after) {
  std::vector<sim::DropSpec> specs;
  for (const model::Material& m : mats) {
    scene::DropScene sc = scene::default_drop_scene();
    sc.spec.material = m;
    sc.spec.count = o.particles;
    sc.spec.seed = static_cast<std::uint64_t>(o.seed);
    sc.spec.after = after;
    sc.spec.settings = settings;
    scene::ImpactChoice c;
    c.probability = 0.5;
    scene::apply_impact(sc, c, "follow-up study");
    specs.push_back(sc.spec);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<sim::DropResult> rs = sim::run_drops(specs, 2);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<FollowStats> out;
  for (size_t m = 0; m < mats.size(); ++m) {
    const sim::DropResult& r = rs[m];
    FollowStats f;
    f.wall = wall;
    f.cpu = r.lane_cpu_seconds;
    f.sieves = sqrt2_sieve_series(specs[m].size, specs[m].settings.d_min);
    std::vector<double> sizes, masses;
    for (const sim::DropParticle& p : r.particles) {
      sizes.insert(sizes.end(), p.progeny_sizes.begin(), p.progeny_sizes.end());
      sizes.insert(sizes.end(), p.fines_sizes.begin(), p.fines_sizes.end());
      masses.insert(masses.end(), p.progeny_masses.begin(), p.progeny_masses.end());
      masses.insert(masses.end(), p.fines_masses.begin(), p.fines_masses.end());
      f.kinetic_end += p.kinetic_energy_end;
      f.broken_first += p.broken;
    }
    f.passing = passing_of(f.sieves, sizes, masses);
    for (const auto& lane : r.events) {
      for (size_t k = 0; k < lane.size(); ++k) {
        if (k > 0) {
          ++f.secondary_events;
          f.secondary_energy += lane[k].energy;
          f.rebreaks += lane[k].broke_a + lane[k].broke_b;
        }
      }
    }
    f.impact = r.impact_energy;
    f.created = r.kinetic_energy_created;
    f.mass_error = r.max_mass_error_relative;
    f.steps = r.steps;
    out.push_back(std::move(f));
  }
  return out;
}

struct FollowErrors {
  double psd = 0, events = 0, energy = 0, rebreaks = 0, kinetic = 0, created = 0, normalised = 0;
};

FollowStats totals(const std::vector<FollowStats>& v) {
  FollowStats t;
  for (const FollowStats& f : v) {
    t.secondary_events += f.secondary_events;
    t.secondary_energy += f.secondary_energy;
    t.rebreaks += f.rebreaks;
    t.kinetic_end += f.kinetic_end;
    t.created += f.created;
    t.impact += f.impact;
    t.mass_error = std::max(t.mass_error, f.mass_error);
    t.steps += f.steps;
    t.cpu += f.cpu;
    t.broken_first += f.broken_first;
    t.wall = f.wall;
  }
  return t;
}

FollowErrors compare(const std::vector<FollowStats>& a, const std::vector<FollowStats>& ref) {
  FollowErrors e;
  auto rel = [](double x, double r) { return std::abs(x - r) / std::max(std::abs(r), 1e-300); };
  for (size_t m = 0; m < a.size(); ++m) {
    for (size_t k = 0; k < a[m].passing.size(); ++k) e.psd = std::max(e.psd, std::abs(a[m].passing[k] - ref[m].passing[k]));
  }
  const FollowStats t = totals(a), r = totals(ref);
  e.events = rel(t.secondary_events, r.secondary_events);
  e.energy = rel(t.secondary_energy, r.secondary_energy);
  e.rebreaks = std::abs(t.rebreaks - r.rebreaks) / std::max(4.0, 1.0 * r.rebreaks);
  e.kinetic = rel(t.kinetic_end, r.kinetic_end);
  e.created = t.created / t.impact;
  e.normalised = std::max({e.psd / kTolPsdPoints, e.events / kTolSecondaryEvents, e.energy / kTolSecondaryEnergy,
                           e.rebreaks / kTolRebreaks, e.kinetic / kTolKinetic, e.created / kTolCreated});
  return e;
}

int run_followup_study(const StudyOptions& o, const std::vector<model::Material>& mats) {
  const double after = parse_quantity(o.after, Dimension::Time, "--after");
  if (!(after > 0)) throw InputError("--after: must be positive");
  StagedDir out(o.out, "study", o.force);
  const sim::SimSettings d;
  std::vector<FollowConfig> grid{{"default", d}};
  auto vary = [&](const std::string& name, auto set) {
    FollowConfig c{name, d};
    set(c.settings);
    grid.push_back(c);
  };
  for (double f : {0.005, 0.02, 0.05, 0.1}) {
    std::ostringstream n;
    n << "max_motion_fraction=" << f;
    vary(n.str(), [f](sim::SimSettings& s) { s.max_motion_fraction = f; });
  }
  vary("step_bound=own_size", [](sim::SimSettings& s) { s.step_bound = sim::StepBound::OwnSize; });
  vary("max_hull_vertices=16", [](sim::SimSettings& s) { s.max_hull_vertices = 16; });
  vary("max_hull_vertices=24", [](sim::SimSettings& s) { s.max_hull_vertices = 24; });
  vary("solver_iterations=50", [](sim::SimSettings& s) { s.solver_iterations = 50; });
  sim::SimSettings rs = d;
  rs.max_motion_fraction /= 10;
  rs.max_time_step /= 10;
  std::cerr << "study --followup: reference run (step bound / 10)\n";
  const std::vector<FollowStats> ref = run_followup(o, mats, rs, after);

  std::ostringstream csv;
  csv << std::setprecision(6)
      << "config,wall_seconds,cpu_seconds,broken_first_impact,steps,psd_gap_points,secondary_events,secondary_events_error,secondary_energy_J,"
         "secondary_energy_error,rebreaks,rebreaks_error,kinetic_energy_end_J,kinetic_energy_error,"
         "energy_created_J,energy_created_relative,mass_error_relative,normalised_error\n";
  nlohmann::ordered_json j;
  j["mode"] = "followup";
  j["after_s"] = after;
  j["particles_per_material"] = o.particles;
  j["tolerances"] = {{"psd_points", kTolPsdPoints}, {"secondary_events_relative", kTolSecondaryEvents},
                     {"secondary_energy_relative", kTolSecondaryEnergy}, {"rebreaks_relative_to_max_ref_4", kTolRebreaks},
                     {"kinetic_energy_end_relative", kTolKinetic}, {"energy_created_relative", kTolCreated}};
  const FollowStats rt = totals(ref);
  j["reference"] = {{"wall_seconds", rt.wall}, {"cpu_seconds", rt.cpu}, {"broken_first_impact", rt.broken_first}, {"steps", rt.steps}, {"secondary_events", rt.secondary_events},
                    {"secondary_energy_J", rt.secondary_energy}, {"rebreaks", rt.rebreaks},
                    {"kinetic_energy_end_J", rt.kinetic_end}, {"energy_created_J", rt.created},
                    {"mass_error_relative", rt.mass_error}};
  csv << "\"reference (step bound / 10)\"," << rt.wall << "," << rt.cpu << "," << rt.broken_first << "," << rt.steps << ",0," << rt.secondary_events << ",0,"
      << rt.secondary_energy << ",0," << rt.rebreaks << ",0," << rt.kinetic_end << ",0," << rt.created << ","
      << rt.created / rt.impact << "," << rt.mass_error << ",0\n";
  std::vector<double> cost, err;
  for (const FollowConfig& c : grid) {
    std::cerr << "study --followup: " << c.name << "\n";
    const std::vector<FollowStats> st = run_followup(o, mats, c.settings, after);
    const FollowErrors e = compare(st, ref);
    const FollowStats t = totals(st);
    csv << '"' << c.name << "\"," << t.wall << "," << t.cpu << "," << t.broken_first << "," << t.steps << "," << e.psd << "," << t.secondary_events << ","
        << e.events << "," << t.secondary_energy << "," << e.energy << "," << t.rebreaks << "," << e.rebreaks << ","
        << t.kinetic_end << "," << e.kinetic << "," << t.created << "," << e.created << "," << t.mass_error << ","
        << e.normalised << "\n";
    j["configs"].push_back({{"config", c.name}, {"wall_seconds", t.wall}, {"cpu_seconds", t.cpu},
                            {"broken_first_impact", t.broken_first}, {"steps", t.steps},
                            {"psd_gap_points", e.psd}, {"secondary_events", t.secondary_events},
                            {"secondary_events_error", e.events}, {"secondary_energy_J", t.secondary_energy},
                            {"secondary_energy_error", e.energy}, {"rebreaks", t.rebreaks},
                            {"rebreaks_error", e.rebreaks}, {"kinetic_energy_end_J", t.kinetic_end},
                            {"kinetic_energy_error", e.kinetic}, {"energy_created_J", t.created},
                            {"energy_created_relative", e.created}, {"mass_error_relative", t.mass_error},
                            {"normalised_error", e.normalised}, {"within_tolerances", e.normalised <= 1.0}});
    cost.push_back(t.cpu);
    err.push_back(std::max(e.normalised, 1e-3));
  }
  const auto front = report::pareto_front(cost, err);
  bool default_on_front = false;
  for (size_t i : front) {
    j["pareto_front"].push_back(grid[i].name);
    default_on_front = default_on_front || i == 0;
  }
  j["default_on_pareto_front"] = default_on_front;
  write_file_atomic(out.file("study.csv"), csv.str());
  write_file_atomic(out.file("study.json"), j.dump(2) + "\n");
  report::Chart ch;
  ch.title = "follow-up: speed against error (" + std::to_string(o.particles) + " drops x " + std::to_string(mats.size()) + " materials, " + o.after + ")";
  ch.x_label = "CPU time of the lanes (s)";
  ch.y_label = "normalised error (1 = at tolerance)";
  ch.log_y = true;
  report::Series all{"settings", cost, err, {}, {}, report::Series::Points, 0};
  report::Series pf{"Pareto front", {}, {}, {}, {}, report::Series::LinePoints, 3};
  for (size_t i : front) {
    pf.x.push_back(cost[i]);
    pf.y.push_back(err[i]);
  }
  ch.series = {all, pf};
  report::write_png(ch, out.file("study.png").string());
  out.commit();
  std::cerr << "study --followup: results in " << o.out << (default_on_front ? " (default on the Pareto front)\n" : "\n");
  return 0;
}

}  // namespace

void add_study_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* c = app.add_subcommand("study", "Speed against error over a grid of settings (reduced validation)");
  c->add_option("--materials", o->materials, "Comma-separated materials")->capture_default_str();
  c->add_option("--particles", o->particles, "Particles per energy")->check(integer_in(1, 100000))->capture_default_str();
  c->add_option("--energy-count", o->energy_count, "Energies per material")->check(integer_in(1, 1000))->capture_default_str();
  c->add_option("--seed", o->seed, "Random seed, 0 .. 2^63-1")->check(integer_in(0, kMaxSeed))->capture_default_str();
  c->add_option("--out", o->out, "Output folder")->capture_default_str();
  add_force_flag(c, o->force);
  c->add_flag("--followup", o->followup,
              "Follow-up mode: drops at P0 = 50 % followed for --after past the first impact, each setting "
              "against a reference with a 10x smaller step bound");
  c->add_option("--after", o->after, "Follow-up time after the first impact (--followup)")->capture_default_str();
  c->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace breaksim::cli
