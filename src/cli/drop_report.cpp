#include "cli/drop_report.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <variant>

#include "core/output_dir.hpp"
#include "core/size_distribution.hpp"
#include "model/tavares.hpp"

namespace breaksim::cli {

nlohmann::ordered_json settings_json(const sim::SimSettings& s) {
  nlohmann::ordered_json j;
  for (const sim::SettingField& f : sim::setting_fields()) {
    std::visit([&](const auto& v) { j[f.json_key] = v; }, sim::setting_value(s, f));
  }
  return j;
}

nlohmann::ordered_json fragmenter_json(const fragmenter::FragmenterSettings& s) {
  nlohmann::ordered_json j;
  for (const fragmenter::FragmenterField& f : fragmenter::fragmenter_fields()) {
    std::visit([&](const auto& v) { j[f.json_key] = v; }, fragmenter::fragmenter_value(s, f));
  }
  return j;
}

void write_drop_outputs(const std::filesystem::path& dir, const scene::DropScene& sc, const sim::DropResult& r) {
  nlohmann::ordered_json j;
  j["scene"] = {{"source", sc.source},
                {"material", sc.spec.material.name},
                {"size_m", sc.spec.size},
                {"shape", sc.shape_name},
                {"count", sc.spec.count},
                {"nominal_energy_J_per_kg", sc.nominal_energy},
                {"impact_velocity_m_per_s", sc.spec.impact_velocity},
                {"model_P0_nominal", model::breakage_probability(sc.spec.material, sc.spec.size, sc.nominal_energy)},
                {"seed", sc.spec.seed},
                {"random_orientation", sc.spec.random_orientation},
                {"time_limit_s", sc.spec.time_limit},
                {"after_s", sc.spec.after}};
  j["settings"] = settings_json(sc.spec.settings);
  j["fragmenter"] = fragmenter_json(sim::fragmenter_settings(sc.spec.settings));  // as the lanes pass them
  nlohmann::ordered_json parts = nlohmann::ordered_json::array();
  int broken = 0;
  for (const sim::DropParticle& p : r.particles) {
    broken += p.broken;
    parts.push_back({{"lane", p.lane},
                     {"broken", p.broken},
                     {"absorbed_specific_energy_J_per_kg", p.absorbed_specific_energy},
                     {"fracture_energy_J_per_kg", p.fracture_energy},
                     {"mass_kg", p.mass},
                     {"t10_target", p.t10_target},
                     {"t10", p.t10},
                     {"t10_resolved", p.t10_resolved},
                     {"fragments", p.fragments},
                     {"fines_mass_kg",
                      [&] {
                        double m = 0;
                        for (double x : p.fines_masses) m += x;
                        return m;
                      }()},
                     {"events", p.events},
                     {"first_impact_time_s", p.first_impact_time},
                     {"end_time_s", p.end_time},
                     {"steps", p.steps}});
  }
  const study::ProgenyPsd psd = study::progeny_psd(sc, r);
  std::ostringstream hash;
  hash << std::hex << std::setw(16) << std::setfill('0') << r.state_hash;
  j["totals"] = {{"particles", r.particles.size()},
                 {"broken", broken},
                 {"initial_mass_kg", r.initial_mass},
                 {"body_mass_kg", r.body_mass},
                 {"fines_mass_kg", r.fines_mass},
                 {"mass_error_relative", r.mass_error_relative},
                 {"max_mass_error_relative", r.max_mass_error_relative},
                 {"impact_kinetic_energy_J", r.impact_energy},
                 {"kinetic_energy_created_J", r.kinetic_energy_created},
                 {"max_psd_error_points", psd.max_error_points},
                 {"bodies_end", r.total_bodies_end},
                 {"max_bodies_per_lane", r.max_bodies},
                 {"wall_seconds", r.wall_seconds},
                 {"cpu_seconds_bullet", r.timing.bullet},
                 {"cpu_seconds_breakage", r.timing.breakage},
                 {"cpu_seconds_fragmenter", r.timing.fragmenter},
                 {"cpu_seconds_collision", r.timing.collision},
                 {"cpu_seconds_solver", r.timing.solver},
                 {"narrowphase_pairs_processed", r.timing.pairs_processed},
                 {"narrowphase_pairs_skipped", r.timing.pairs_skipped},
                 {"separation_bound_gjk_queries", r.timing.pairs_probed},
                 {"step_bound_gjk_queries", r.timing.step_bound_probes},
                 {"threads", r.threads},
                 {"steps", r.steps},
                 {"state_hash", hash.str()}};
  j["particles"] = parts;
  write_file_atomic(dir / "summary.json", j.dump(2) + "\n");

  std::ostringstream ev;
  ev << std::setprecision(10);
  ev << "lane,time_s,body_a,body_b,approach_speed_m_per_s,specific_energy_a_J_per_kg,specific_energy_b_J_per_kg,"
        "damage_before_a,damage_after_a,damage_before_b,damage_after_b,broke_a,broke_b\n";
  for (size_t l = 0; l < r.events.size(); ++l) {
    for (const sim::ContactEvent& e : r.events[l]) {
      ev << l << "," << e.time << "," << e.body_a << "," << (e.body_b < 0 ? std::string("anvil") : std::to_string(e.body_b))
         << "," << e.approach_speed << "," << e.specific_energy_a << "," << e.specific_energy_b << "," << e.damage_before_a << ","
         << e.damage_after_a << "," << e.damage_before_b << "," << e.damage_after_b << "," << e.broke_a << "," << e.broke_b
         << "\n";
    }
  }
  write_file_atomic(dir / "events.csv", ev.str());

  std::ostringstream ps;
  ps << std::setprecision(10) << "size_m,model_passing_percent,passing_percent,resolved_passing_percent\n";
  for (size_t k = 0; k < psd.sieves.size(); ++k) {
    ps << psd.sieves[k] << "," << psd.model_passing[k] << "," << psd.passing[k] << "," << psd.resolved[k] << "\n";
  }
  write_file_atomic(dir / "psd.csv", ps.str());
}

}  // namespace breaksim::cli
