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
#include "study/settings_study.hpp"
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
  int repeats = 1;
};

int run_followup_study(const StudyOptions& o, const std::vector<model::Material>& mats);

int run(const StudyOptions& o) {
  if (o.particles < 1 || o.energy_count < 1) throw InputError("--particles and --energy-count must be at least 1");
  if (o.repeats != 1 && !o.followup) throw InputError("--repeats: only with --followup");
  std::vector<model::Material> mats;
  for (const std::string& item : split_list(o.materials, "--materials")) mats.push_back(scene::load_material(item));
  if (o.followup) return run_followup_study(o, mats);
  StagedDir out(o.out, "study", o.force);

  using study::Config;
  using study::Errors;
  const auto evaluate = [&](const Config& c) {
    return study::evaluate(mats, c, o.particles, o.energy_count, static_cast<std::uint64_t>(o.seed));
  };
  const std::vector<Config> grid = study::default_grid();
  const Config ref = study::reference_config();
  std::cerr << "study: reference run (steps / 10)\n";
  const Errors eref = evaluate(ref);

  std::vector<Errors> res;
  for (const Config& c : grid) {
    std::cerr << "study: " << c.name << "\n";
    Errors e = evaluate(c);
    study::score_against_reference(e, eref);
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
    j["configs"].push_back({{"config", grid[k].name},
                            {"threads", grid[k].threads},
                            {"wall_seconds", e.wall},
                            {"breakage_deviation", e.breakage_deviation},
                            {"t10_error_points", e.t10_error},
                            {"max_psd_gap_points", e.psd_gap},
                            {"rebound_energy_ratio", e.rebound},
                            {"rebound_error", e.rebound_error},
                            {"mass_error_relative", e.mass_error},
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
  c.title = "speed against error (" + std::to_string(o.particles) + " particles x " + std::to_string(o.energy_count) +
            " energies x " + std::to_string(mats.size()) + " materials)";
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

int run_followup_study(const StudyOptions& o, const std::vector<model::Material>& mats) {
  const double after = parse_quantity(o.after, Dimension::Time, "--after");
  if (!(after > 0)) throw InputError("--after: must be positive");
  StagedDir out(o.out, "study", o.force);
  using study::FollowConfig;
  using study::FollowErrors;
  using study::FollowStats;
  using namespace study::followup_tolerance;
  const auto followup = [&](const std::vector<model::Material>& m, const sim::SimSettings& settings, double t) {
    return study::run_followup(m, settings, o.particles, static_cast<std::uint64_t>(o.seed), t);
  };
  std::vector<FollowConfig> grid = study::default_followup_grid();
  const size_t n_settings = grid.size();
  // Last row: the noise floor (not a candidate setting, not on the Pareto front).
  grid.push_back({"noise floor: reference, step cap x 0.97", study::followup_reference_perturbed(sim::SimSettings{})});
  const sim::SimSettings rs = study::followup_reference(sim::SimSettings{});
  std::cerr << "study --followup: reference run (step bound / 10)\n";
  const std::vector<FollowStats> ref = followup(mats, rs, after);

  std::ostringstream csv;
  csv << std::setprecision(6)
      << "config,wall_seconds,cpu_seconds,broken_first_impact,steps,psd_gap_points,secondary_events,secondary_events_error,"
         "secondary_events_noise,secondary_energy_J,secondary_energy_error,secondary_energy_noise,rebreaks,rebreaks_error,kinetic_energy_end_J,kinetic_energy_error,"
         "energy_created_J,energy_created_relative,mass_error_relative,face_on_error,normalised_error\n";
  nlohmann::ordered_json j;
  j["mode"] = "followup";
  j["after_s"] = after;
  j["particles_per_material"] = o.particles;
  j["repeats"] = o.repeats;
  j["tolerances"] = {{"psd_points", kTolPsdPoints},
                     {"secondary_events_relative", kTolSecondaryEvents},
                     {"secondary_energy_relative", kTolSecondaryEnergy},
                     {"rebreaks_relative_to_max_ref_4", kTolRebreaks},
                     {"kinetic_energy_end_relative", kTolKinetic},
                     {"energy_created_relative", kTolCreated},
                     {"face_on_error", kTolFaceOn}};
  const FollowStats rt = study::totals(ref);
  j["reference"] = {{"wall_seconds", rt.wall},
                    {"cpu_seconds", rt.cpu},
                    {"broken_first_impact", rt.broken_first},
                    {"steps", rt.steps},
                    {"secondary_events", rt.secondary_events},
                    {"secondary_energy_J", rt.secondary_energy},
                    {"rebreaks", rt.rebreaks},
                    {"kinetic_energy_end_J", rt.kinetic_end},
                    {"energy_created_J", rt.created},
                    {"mass_error_relative", rt.mass_error},
                    {"face_on_error", rt.face_on_error}};
  csv << "\"reference (step bound / 10)\"," << rt.wall << "," << rt.cpu << "," << rt.broken_first << "," << rt.steps << ",0,"
      << rt.secondary_events << ",0,0," << rt.secondary_energy << ",0,0," << rt.rebreaks << ",0," << rt.kinetic_end << ",0,"
      << rt.created << "," << rt.created / rt.impact << "," << rt.mass_error << "," << rt.face_on_error << ",0\n";
  std::vector<double> cost, cost_lo, cost_hi, err;
  double error_noise = 0.0;  // the noise floor's normalised error
  std::vector<FollowStats> totals;
  std::vector<FollowErrors> errors;
  for (size_t i = 0; i < grid.size(); ++i) {
    std::cerr << "study --followup: " << grid[i].name << "\n";
    const std::vector<FollowStats> st = followup(mats, grid[i].settings, after);
    errors.push_back(study::compare(st, ref));
    totals.push_back(study::totals(st));
  }
  // --repeats: the settings' runs again, round after round over the grid (so a slow spell of
  // the machine falls on every setting alike); each run must reproduce the first one's results
  // exactly (same seed, same binary), and a setting's CPU time is the median of its runs.
  const std::vector<std::vector<double>> cpu_runs = study::repeat_followup(
      grid, n_settings, o.repeats, totals, [&](const sim::SimSettings& s) { return followup(mats, s, after); },
      [&](int r, const std::string& name) {
        std::cerr << "study --followup: repeat " << r << " of " << o.repeats << ": " << name << "\n";
      });
  for (size_t i = 0; i < grid.size(); ++i) {
    const FollowConfig& c = grid[i];
    const bool noise_floor = i >= n_settings;
    const FollowErrors& e = errors[i];
    const FollowStats& t = totals[i];
    csv << '"' << c.name << "\"," << t.wall << "," << t.cpu << "," << t.broken_first << "," << t.steps << "," << e.psd << ","
        << t.secondary_events << "," << e.events << "," << e.events_noise << "," << t.secondary_energy << "," << e.energy << ","
        << e.energy_noise << "," << t.rebreaks << "," << e.rebreaks << "," << t.kinetic_end << "," << e.kinetic << ","
        << t.created << "," << e.created << "," << t.mass_error << "," << e.face_on << "," << e.normalised << "\n";
    j["configs"].push_back({{"config", c.name},
                            {"wall_seconds", t.wall},
                            {"cpu_seconds", t.cpu},
                            {"cpu_seconds_runs", cpu_runs[i]},
                            {"broken_first_impact", t.broken_first},
                            {"steps", t.steps},
                            {"psd_gap_points", e.psd},
                            {"secondary_events", t.secondary_events},
                            {"secondary_events_error", e.events},
                            {"secondary_events_noise", e.events_noise},
                            {"secondary_energy_J", t.secondary_energy},
                            {"secondary_energy_error", e.energy},
                            {"secondary_energy_noise", e.energy_noise},
                            {"rebreaks", t.rebreaks},
                            {"rebreaks_error", e.rebreaks},
                            {"kinetic_energy_end_J", t.kinetic_end},
                            {"kinetic_energy_error", e.kinetic},
                            {"energy_created_J", t.created},
                            {"energy_created_relative", e.created},
                            {"mass_error_relative", t.mass_error},
                            {"face_on_error", e.face_on},
                            {"normalised_error", e.normalised},
                            {"within_tolerances", e.normalised <= 1.0},
                            {"noise_floor", noise_floor}});
    if (!noise_floor) {
      cost.push_back(t.cpu);
      // t.cpu is the median of these runs (the first run alone when not repeated).
      const auto [fastest, slowest] = std::minmax_element(cpu_runs[i].begin(), cpu_runs[i].end());
      cost_lo.push_back(*fastest);
      cost_hi.push_back(*slowest);
      err.push_back(std::max(e.normalised, 1e-3));
    } else if (!(e.normalised <= error_noise)) {
      error_noise = e.normalised;  // NaN stays NaN (no front beyond the noise then)
    }
  }
  const auto front = report::pareto_front(cost, err);
  bool default_on_front = false;
  for (size_t i : front) {
    j["pareto_front"].push_back(grid[i].name);
    default_on_front = default_on_front || i == 0;
  }
  j["default_on_pareto_front"] = default_on_front;
  // The front with the measurements' noise: a setting dominates another only if it is no worse on
  // the medians and better beyond the noise, its slowest run faster than the other's fastest or
  // its error lower by more than the noise floor's (report::pareto_front_beyond_noise).
  // (Without a finite noise floor, e.g. a NaN error, there is none: null in the JSON.)
  bool default_on_robust = false;
  if (std::isfinite(error_noise)) {
    const auto robust = report::pareto_front_beyond_noise(cost, cost_lo, cost_hi, err, error_noise);
    j["pareto_front_beyond_noise"] = nlohmann::ordered_json::array();
    for (size_t i : robust) {
      j["pareto_front_beyond_noise"].push_back(grid[i].name);
      default_on_robust = default_on_robust || i == 0;
    }
    j["pareto_error_noise"] = error_noise;
    j["default_on_pareto_front_beyond_noise"] = default_on_robust;
  } else {
    j["pareto_front_beyond_noise"] = nullptr;
    j["pareto_error_noise"] = nullptr;
    j["default_on_pareto_front_beyond_noise"] = nullptr;
  }
  write_file_atomic(out.file("study.csv"), csv.str());
  write_file_atomic(out.file("study.json"), j.dump(2) + "\n");
  report::Chart ch;
  ch.title = "follow-up: speed against error (" + std::to_string(o.particles) + " drops x " + std::to_string(mats.size()) +
             " materials, " + o.after + ")";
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
  std::cerr << "study --followup: results in " << o.out << " (default " << (default_on_front ? "on" : "off")
            << " the Pareto front of the medians, " << (default_on_robust ? "on" : "off") << " the front beyond the noise)\n";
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
  c->add_option("--repeats", o->repeats,
                "Runs of each setting (--followup), round after round; its CPU time is their median (the results must "
                "repeat exactly)")
      ->check(integer_in(1, 100))
      ->capture_default_str();
  c->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace breaksim::cli
