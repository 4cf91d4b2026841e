#include "cli/drop_report.hpp"

#include "fragmenter/fragmenter.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/output_dir.hpp"
#include "core/size_distribution.hpp"
#include "model/tavares.hpp"

namespace breaksim::cli {

nlohmann::ordered_json settings_json(const sim::SimSettings& s) {
  return {{"max_time_step_s", s.max_time_step},
          {"min_time_step_s", s.min_time_step},
          {"max_motion_fraction", s.max_motion_fraction},
          {"solver_iterations", s.solver_iterations},
          {"solver_tolerance_m_per_s", s.solver_tolerance},
          {"restitution", s.restitution},
          {"friction", s.friction},
          {"margin_fraction", s.margin_fraction},
          {"restitution_velocity_threshold_m_per_s", s.restitution_velocity_threshold},
          {"max_hull_vertices", s.max_hull_vertices},
          {"rest_linear_speed_m_per_s", s.rest_linear_speed},
          {"rest_angular_speed_rad_per_s", s.rest_angular_speed},
          {"rest_time_s", s.rest_time},
          {"min_specific_energy_J_per_kg", s.min_specific_energy},
          {"contact_energy", s.contact_energy == sim::ContactEnergy::EffectiveMass ? "effective_mass" : "centroid"},
          {"d_min_m", s.d_min},
          {"e50b", s.e50b_reading == model::E50bReading::Exact ? "exact" : "literal"},
          {"progeny", s.progeny_model == model::ProgenyModel::IncompleteBeta ? "beta" : "gaudin"},
          {"inherit_damage", s.inherit_damage},
          {"spawn_velocity", s.spawn_velocity == sim::SpawnVelocity::PostLoading ? "post_loading" : "pre_impact"},
          {"impact_refinement", s.impact_refinement},
          {"rebreak", s.rebreak},
          {"anvil_youngs_modulus_Pa", s.anvil_youngs_modulus},
          {"anvil_poisson_ratio", s.anvil_poisson_ratio},
          {"gravity_m_per_s2", s.gravity}};
}

ProgenyPsd progeny_psd(const scene::DropScene& sc, const sim::DropResult& r) {
  ProgenyPsd out;
  const double L = sc.spec.size;
  out.sieves = fragmenter::fine_sieves(L, sc.spec.settings.d_min);  // 2^(1/8) grid with the model's anchors
  out.model_passing.assign(out.sieves.size(), 0.0);
  std::vector<double> sizes, masses, rsizes, rmasses;
  double mass = 0;
  for (const sim::DropParticle& p : r.particles) {
    if (!p.broken) continue;
    ++out.broken;
    const SizeDistribution d = model::progeny_distribution(sc.spec.material, L, p.t10_target, sc.spec.settings.progeny_model);
    for (size_t k = 0; k < out.sieves.size(); ++k) out.model_passing[k] += p.mass * d.passing(out.sieves[k]);
    mass += p.mass;
    sizes.insert(sizes.end(), p.progeny_sizes.begin(), p.progeny_sizes.end());
    masses.insert(masses.end(), p.progeny_masses.begin(), p.progeny_masses.end());
    rsizes.insert(rsizes.end(), p.progeny_sizes.begin(), p.progeny_sizes.end());
    rmasses.insert(rmasses.end(), p.progeny_masses.begin(), p.progeny_masses.end());
    sizes.insert(sizes.end(), p.fines_sizes.begin(), p.fines_sizes.end());
    masses.insert(masses.end(), p.fines_masses.begin(), p.fines_masses.end());
  }
  if (out.broken == 0) {
    out.passing.assign(out.sieves.size(), 0.0);
    out.resolved.assign(out.sieves.size(), 0.0);
    return out;
  }
  for (double& v : out.model_passing) v /= mass;
  out.passing = passing_of(out.sieves, sizes, masses);
  out.resolved = passing_of(out.sieves, rsizes, rmasses);
  out.t10 = passing_of({L / 10}, sizes, masses)[0];
  out.t10_resolved = passing_of({L / 10}, rsizes, rmasses)[0];
  // Standard error of the mass-weighted mean over particles: sqrt(sum m_i^2 (p_i - p)^2) / sum m_i.
  out.standard_error.assign(out.sieves.size(), 0.0);
  if (out.broken > 1) {
    std::vector<double> ss(out.sieves.size(), 0.0);
    double msum = 0;
    for (const sim::DropParticle& p : r.particles) {
      if (!p.broken) continue;
      std::vector<double> sz = p.progeny_sizes, ms = p.progeny_masses;
      sz.insert(sz.end(), p.fines_sizes.begin(), p.fines_sizes.end());
      ms.insert(ms.end(), p.fines_masses.begin(), p.fines_masses.end());
      const std::vector<double> pi = passing_of(out.sieves, sz, ms);
      for (size_t k = 0; k < out.sieves.size(); ++k) ss[k] += p.mass * p.mass * (pi[k] - out.passing[k]) * (pi[k] - out.passing[k]);
      msum += p.mass;
    }
    const double n = out.broken;
    for (size_t k = 0; k < ss.size(); ++k) out.standard_error[k] = std::sqrt(ss[k] * n / (n - 1)) / msum;
  }
  for (size_t k = 0; k < out.sieves.size(); ++k) {
    const double gap = std::abs(out.passing[k] - out.model_passing[k]);
    out.max_error_points = std::max(out.max_error_points, gap);
    if (gap > std::max(2.0, 1.96 * out.standard_error[k])) out.consistent = false;
  }
  return out;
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
                     {"fines_mass_kg", [&] { double m = 0; for (double x : p.fines_masses) m += x; return m; }()},
                     {"events", p.events},
                     {"first_impact_time_s", p.first_impact_time},
                     {"end_time_s", p.end_time},
                     {"steps", p.steps}});
  }
  const ProgenyPsd psd = progeny_psd(sc, r);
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
         << "," << e.approach_speed << "," << e.specific_energy_a << "," << e.specific_energy_b << "," << e.damage_before_a
         << "," << e.damage_after_a << "," << e.damage_before_b << "," << e.damage_after_b << "," << e.broke_a << ","
         << e.broke_b << "\n";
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
