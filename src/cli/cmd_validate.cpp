#include "cli/cmd_validate.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <set>
#include <memory>
#include <sstream>
#include <variant>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli/cli_common.hpp"
#include "cli/drop_report.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/random.hpp"
#include "core/text.hpp"
#include "core/units.hpp"
#include "model/tavares.hpp"
#include "report/plot.hpp"
#include "scene/materials.hpp"
#include "study/repeated.hpp"
#include "study/validation.hpp"

namespace breaksim::cli {
namespace {

struct ValidateOptions {
  std::string materials = "copper_ore,limestone";
  std::string energies, scene, out = "results/validate";
  int particles = 48, threads = 0, energy_count = 16;
  long long seed = 1;
  bool repeated = false, follow = false;
  std::string fractions = "0.3,0.5,0.7";
  std::string contact_energy;
  int max_impacts = 60;
  bool force = false, allow_long = false;
};

// Progress bar on a terminal only: current material and energy, drops done, time left.
class Progress {
public:
  Progress(int total) : total_(total), tty_(isatty(STDERR_FILENO)), t0_(std::chrono::steady_clock::now()) {}
  void update(const std::string& what, int done) {
    if (!tty_) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double left = done > 0 ? el * (total_ - done) / done : 0;
    const int w = 30, fill = total_ > 0 ? w * done / total_ : w;
    std::cerr << "\r[" << std::string(fill, '#') << std::string(w - fill, '.') << "] " << done << "/" << total_ << " " << what
              << ", " << static_cast<int>(left) << " s left   " << std::flush;
  }
  void finish() {
    if (tty_) std::cerr << "\n";
  }

private:
  int total_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
};

nlohmann::ordered_json row_json(const study::EnergyRow& r) {
  nlohmann::ordered_json j;
  for (const study::EnergyColumn& c : study::energy_columns()) {
    std::visit([&](auto v) { j[c.json_key] = v; }, c.value(r));
  }
  return j;
}

void write_plots(const std::filesystem::path& dir, const model::Material& mat, double L, const study::MaterialResult& res) {
  using report::Chart;
  using report::Series;
  const std::string name = res.material;          // for titles
  const std::string file = safe_file_name(name);  // for file names: never a path
  // Breakage probability: model curve, simulated fractions with 95 % intervals.
  Chart p;
  p.title = name + ", " + std::to_string(L * 1e3).substr(0, 4) + " mm: breakage probability";
  p.x_label = "specific impact energy (J/kg)";
  p.y_label = "fraction broken";
  p.log_x = true;
  p.y_range = report::AxisRange{0.0, 1.0};
  p.legend = report::LegendPosition::TopLeft;
  Series model{"model P0(E)", {}, {}, {}, {}, Series::Line, 0};
  const double e_lo = res.rows.front().nominal_energy * 0.5,
               e_hi = std::min(res.rows.back().nominal_energy * 1.2, model::emax(mat, L) * 0.999);
  for (int k = 0; k <= 200; ++k) {
    const double e = e_lo * std::pow(e_hi / e_lo, k / 200.0);
    model.x.push_back(e);
    model.y.push_back(model::breakage_probability(mat, L, e));
  }
  Series sim{"simulated, 95 % interval (vs nominal energy)", {}, {}, {}, {}, Series::Points, 3};
  Series abs{"model at the absorbed energies", {}, {}, {}, {}, Series::Points, 2};
  for (const study::EnergyRow& r : res.rows) {
    sim.x.push_back(r.nominal_energy);
    sim.y.push_back(r.fraction_broken);
    sim.y_low.push_back(r.ci95_low);
    sim.y_high.push_back(r.ci95_high);
    abs.x.push_back(r.nominal_energy);
    abs.y.push_back(r.model_P0_absorbed);
  }
  p.series = {model, abs, sim};
  report::write_png(p, (dir / (file + "_probability.png")).string());

  // t10 against energy.
  Chart t;
  t.title = name + ": t#d10#u of the progeny";
  t.x_label = "specific impact energy (J/kg)";
  t.y_label = "t#d10#u (mass % passing L/10)";
  t.log_x = true;
  t.legend = report::LegendPosition::TopLeft;
  Series tm{"model t#d10#u at the nominal energy", {}, {}, {}, {}, Series::Line, 0};
  for (size_t k = 0; k < model.x.size(); ++k) {
    tm.x.push_back(model.x[k]);
    tm.y.push_back(model::t10(mat, L, model.x[k]));
  }
  Series ts{"simulated: fragments + fines", {}, {}, {}, {}, Series::Points, 3};
  Series tr{"simulated: fragments only", {}, {}, {}, {}, Series::Points, 1};
  Series tb{"model at the breaking energies", {}, {}, {}, {}, Series::Points, 2};
  for (const study::EnergyRow& r : res.rows) {
    if (r.broken == 0) continue;
    ts.x.push_back(r.nominal_energy);
    ts.y.push_back(r.t10);
    tr.x.push_back(r.nominal_energy);
    tr.y.push_back(r.t10_resolved);
    tb.x.push_back(r.nominal_energy);
    tb.y.push_back(r.model_t10);
  }
  t.series = {tm};
  if (!ts.x.empty()) t.series.insert(t.series.end(), {tb, ts, tr});
  report::write_png(t, (dir / (file + "_t10.png")).string());

  // Progeny size distributions at four energies with breakage (Figs. 5-6 of the paper).
  std::vector<const study::EnergyRow*> broken;
  for (const study::EnergyRow& r : res.rows)
    if (r.broken > 0) broken.push_back(&r);
  if (broken.empty()) return;
  std::vector<size_t> picks;
  for (size_t q = 0; q < 4; ++q) {
    const size_t i = q * (broken.size() - 1) / 3;
    if (picks.empty() || picks.back() != i) picks.push_back(i);
  }
  std::vector<Chart> panels;
  for (size_t i : picks) {
    const study::EnergyRow& r = *broken[i];
    Chart c;
    std::ostringstream title;
    title << name << ", " << std::setprecision(4) << r.nominal_energy << " J/kg (" << r.broken << " broken)";
    c.title = title.str();
    c.x_label = "size (mm)";
    c.y_label = "cumulative mass % passing";
    c.log_x = true;
    c.log_y = true;
    c.legend = report::LegendPosition::BottomRight;
    Series m{"model", {}, {}, {}, {}, Series::Line, 0};
    Series s{"simulated", {}, {}, {}, {}, Series::LinePoints, 3};
    for (size_t k = 0; k < r.sieves.size(); ++k) {
      if (r.model_passing[k] > 0) {
        m.x.push_back(r.sieves[k] * 1e3);
        m.y.push_back(r.model_passing[k]);
      }
      if (r.passing[k] > 0) {
        s.x.push_back(r.sieves[k] * 1e3);
        s.y.push_back(r.passing[k]);
      }
    }
    c.series = {m, s};
    panels.push_back(c);
  }
  report::write_png_grid(panels, panels.size() > 2 ? 2 : 1, panels.size() > 1 ? 2 : 1, (dir / (file + "_psd.png")).string());
}

std::string table_csv(const study::MaterialResult& res) {
  std::ostringstream o;
  o << std::setprecision(8);
  const std::vector<study::EnergyColumn>& columns = study::energy_columns();
  for (size_t k = 0; k < columns.size(); ++k) o << (k ? "," : "") << columns[k].csv_key;
  o << "\n";
  for (const study::EnergyRow& r : res.rows) {
    for (size_t k = 0; k < columns.size(); ++k) {
      o << (k ? "," : "");
      std::visit([&](auto v) { o << v; }, columns[k].value(r));
    }
    o << "\n";
  }
  return o.str();
}

// Repeated impacts at fixed fractions of E50 until breakage, against the damage law.
int run_repeated(const ValidateOptions& o, const std::vector<model::Material>& mats, scene::DropScene base) {
  std::vector<double> fractions = parse_quantity_list(o.fractions, Dimension::Dimensionless, "--fractions");
  for (double f : fractions)
    if (!(f > 0 && f < 1)) throw InputError("--fractions: each must be in (0, 1)");
  StagedDir out(o.out, "validate-repeated", o.force);
  nlohmann::ordered_json j;
  j["mode"] = "repeated";
  std::ostringstream csv;
  csv << "material,fraction_of_E50,particle,fracture_energy_J_per_kg,absorbed_J_per_kg,impacts_simulated,impacts_model,"
         "impacts_model_nominal\n";
  const auto t0 = std::chrono::steady_clock::now();
  for (const model::Material& mat : mats) {
    for (double f : fractions) {
      const study::RepeatedCase rc =
          study::run_repeated_impacts(mat, base.spec, f, o.particles, static_cast<std::uint64_t>(o.seed), o.max_impacts);
      for (const study::RepeatedParticle& p : rc.rows) {
        csv << mat.name << "," << f << "," << p.index << "," << p.fracture_energy << "," << p.absorbed << ","
            << p.impacts_simulated << "," << p.impacts_model << "," << p.impacts_model_nominal << "\n";
      }
      j["results"].push_back({{"material", mat.name},
                              {"fraction_of_E50", f},
                              {"impact_energy_J_per_kg", rc.impact_energy},
                              {"particles", o.particles},
                              {"broken_within_max_impacts", rc.broken},
                              {"same_count_as_model", rc.same_count_as_model},
                              {"histogram_simulated", rc.histogram_simulated},
                              {"histogram_model", rc.histogram_model},
                              {"histogram_model_at_nominal_energy", rc.histogram_model_nominal}});
      std::cerr << "repeated: " << mat.name << " at " << f << " E50: " << rc.same_count_as_model << "/" << o.particles
                << " at the impact count the damage law predicts (or both unbroken after --max-impacts)\n";
    }
  }
  j["max_impacts"] = o.max_impacts;
  j["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomic(out.file("repeated.json"), j.dump(2) + "\n");
  write_file_atomic(out.file("repeated.csv"), csv.str());
  out.commit();
  return 0;
}

int run(const ValidateOptions& o) {
  if (o.particles < 1) throw InputError("--particles: must be at least 1");
  if (o.energy_count < 1) throw InputError("--energy-count: must be at least 1");
  scene::DropScene base = o.scene.empty() ? scene::default_drop_scene() : scene::load_drop_scene(o.scene);
  base.spec.seed = static_cast<std::uint64_t>(o.seed);
  base.spec.stop_after_first_impact = !o.follow;
  if (!o.contact_energy.empty())
    base.spec.settings.contact_energy = scene::parse_contact_energy(o.contact_energy, "--contact-energy");
  const std::vector<double> given =
      o.energies.empty() ? std::vector<double>{} : parse_quantity_list(o.energies, Dimension::SpecificEnergy, "--energies");
  const study::ValidationPlan plan = study::plan_validation(base, split_list(o.materials, "--materials"), given, o.energy_count,
                                                            o.particles, o.follow, o.allow_long);
  const std::vector<model::Material>& mats = plan.materials;
  if (o.repeated) return run_repeated(o, mats, base);
  const int total = plan.total_drops;
  StagedDir out(o.out, "validate", o.force);  // validated before any simulation
  Progress bar(total);
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::ordered_json j;
  j["setup"] = {{"size_m", base.spec.size},
                {"shape", base.shape_name},
                {"particles", o.particles},
                {"seed", o.seed},
                {"progeny_collected", o.follow ? "after the bodies come to rest" : "right after the first impact"}};
  int inside = 0, rows_total = 0, t10_ok = 0, psd_ok = 0, psd_consistent = 0;
  double pooled_gap_max = 0;
  // Every material and energy in one queue of drops: no barrier between energies.
  const std::vector<study::MaterialResult> all =
      study::run_plan(plan, o.threads, [&](int done, int) { bar.update("drops", done); });
  for (size_t m = 0; m < mats.size(); ++m) {
    const study::MaterialResult& res = all[m];
    nlohmann::ordered_json mj = {{"material", res.material}, {"E50_J_per_kg", model::e50(mats[m], base.spec.size)}};
    for (const study::EnergyRow& r : res.rows) {
      mj["energies"].push_back(row_json(r));
      ++rows_total;
      inside += r.model_inside_ci;
      t10_ok += r.broken == 0 || std::abs(r.t10 - r.model_t10) <= 0.5;
      psd_ok += r.broken == 0 || r.max_psd_error_points <= 2.0;
      psd_consistent += r.broken == 0 || r.psd_consistent;
    }
    // Pooled over the energies: the progeny of all broken particles against the model.
    {
      const study::PooledPsdGap pooled = study::pooled_psd_gap(res);
      mj["pooled_psd_gap_points"] = pooled.gap_points;
      mj["pooled_broken"] = pooled.broken;
      pooled_gap_max = std::max(pooled_gap_max, pooled.gap_points);
    }
    j["materials"].push_back(mj);
    write_file_atomic(out.file(safe_file_name(res.material) + ".csv"), table_csv(res));
    write_plots(out.staging(), mats[m], base.spec.size, res);
  }
  bar.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["targets"] = {{"energies", rows_total},
                  {"model_inside_ci95", inside},
                  {"t10_within_0.5_points", t10_ok},
                  {"psd_within_2_points", psd_ok},
                  {"psd_consistent_with_model", psd_consistent},
                  {"pooled_psd_gap_points", pooled_gap_max}};
  j["wall_seconds"] = wall;
  j["threads"] = o.threads;
  j["settings"] = settings_json(base.spec.settings);
  j["fragmenter"] = fragmenter_json(sim::fragmenter_settings(base.spec.settings));
  write_file_atomic(out.file("summary.json"), j.dump(2) + "\n");
  out.commit();
  std::cerr << "validate: " << inside << "/" << rows_total
            << " energies with the model inside the 95 % interval, t10 within 0.5 points at " << t10_ok
            << ", PSD within 2 points at " << psd_ok << " (within max(2 points, 1.96 standard errors) at " << psd_consistent
            << "; pooled over the energies within " << pooled_gap_max << " points); " << wall << " s wall; results in " << o.out
            << "\n";
  return 0;
}

}  // namespace

void add_validate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* c = app.add_subcommand("validate", "Reproduce the paper's drop test (2 materials x 16 energies) against the model");
  c->add_option("--materials", o->materials, "Comma-separated materials")->capture_default_str();
  c->add_option("--energies", o->energies, "Comma-separated nominal energies (J/kg) instead of the 16 of the paper");
  c->add_option("--energy-count", o->energy_count, "Number of energies spanning P0 = 0.1 % .. 99.99 %")
      ->check(integer_in(1, 1000))
      ->capture_default_str();
  c->add_option("--particles", o->particles, "Particles per energy")->check(integer_in(1, 100000))->capture_default_str();
  c->add_option("--scene", o->scene, "Scene file for shape, size and settings");
  c->add_option("--threads", o->threads, "Worker threads (default: all cores)")->check(integer_in(0, 1024));
  c->add_option("--seed", o->seed, "Random seed, 0 .. 2^63-1")->check(integer_in(0, kMaxSeed))->capture_default_str();
  c->add_option("--out", o->out, "Output folder")->capture_default_str();
  c->add_flag("--follow", o->follow, "Follow the progeny until it comes to rest (slower) instead of collecting it as spawned");
  c->add_option("--contact-energy", o->contact_energy,
                "Event energy: effective_mass (1/2 m_eff v_n^2, default) or centroid (1/2 m (v_cm.n)^2 = v^2/2 for a drop)");
  c->add_flag("--repeated", o->repeated, "Repeated impacts at fixed fractions of E50 until breakage");
  c->add_option("--fractions", o->fractions, "With --repeated: fractions of E50")->capture_default_str();
  c->add_option("--max-impacts", o->max_impacts, "With --repeated: impacts before giving up")
      ->check(integer_in(1, 100000))
      ->capture_default_str();
  add_force_flag(c, o->force);
  c->add_flag("--allow-long-run", o->allow_long, "With --follow: run even if the estimated step count exceeds the bound");
  c->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace breaksim::cli
