#include "study/settings_study.hpp"

#include <sstream>
#include <string>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"
#include "core/size_distribution.hpp"
#include "core/statistics.hpp"
#include "scene/drop_scene.hpp"
#include "sim/drop.hpp"
#include "study/validation.hpp"

namespace breaksim::study {

Errors evaluate(const std::vector<model::Material>& mats, const Config& c, int particles, int energy_count, std::uint64_t seed) {
  Errors e;
  scene::DropScene base = scene::default_drop_scene();
  base.spec.seed = seed;
  base.spec.stop_after_first_impact = true;
  base.spec.settings = c.settings;
  const auto t0 = std::chrono::steady_clock::now();
  int rows = 0, rebound_rows = 0;
  std::vector<scene::DropScene> bases;
  std::vector<std::vector<double>> energies;
  for (const model::Material& m : mats) {
    bases.push_back(base);
    bases.back().spec.material = m;
    energies.push_back(validation_energies(m, base.spec.size, energy_count));
  }
  for (const MaterialResult& r : run_validations(bases, energies, particles, c.threads, {})) {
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

void score_against_reference(Errors& e, const Errors& reference) {
  e.rebound_error = std::abs(e.rebound - reference.rebound);
  e.normalised = std::max({e.breakage_deviation / 1.0, e.t10_error / 0.5, e.psd_gap / 2.0, e.rebound_error / 0.01});
}

std::vector<FollowStats> run_followup(const std::vector<model::Material>& mats, const sim::SimSettings& settings, int particles,
                                      std::uint64_t seed, double after) {
  std::vector<sim::DropSpec> specs;
  for (const model::Material& m : mats) {
    scene::DropScene sc = scene::default_drop_scene();
    sc.spec.material = m;
    sc.spec.count = particles;
    sc.spec.seed = seed;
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
      int n = 0;
      double en = 0;
      for (size_t k = 1; k < lane.size(); ++k) {
        ++n;
        en += lane[k].energy;
        f.rebreaks += lane[k].broke_a + lane[k].broke_b;
      }
      f.secondary_events += n;
      f.secondary_energy += en;
      f.lane_events.push_back(n);
      f.lane_energy.push_back(en);
    }
    f.impact = r.impact_energy;
    f.created = r.kinetic_energy_created;
    f.mass_error = r.max_mass_error_relative;
    f.steps = r.steps;
    f.face_on_error = face_on_error(mats[m], settings);
    out.push_back(std::move(f));
  }
  return out;
}

double face_on_error(const model::Material& mat, const sim::SimSettings& settings) {
  const double a = 5e-3, v = 10.0, exact = v * v / 8;
  sim::SimSettings s = settings;
  s.gravity = 0;
  double worst = 0;
  for (double gap : {9.95e-6, 9.99e-6, 1e-5, 1.001e-5, 1.98e-5, 2e-5, 3.3e-5, 3e-4, 1e-3}) {
    sim::Lane lane(mat, s, 1, sim::AnvilDefinition::none());
    for (int k = 0; k < 2; ++k) {
      sim::InitialBody b;
      b.shape = transformed(make_box(Vec3::Constant(a / 2)), Mat3::Identity(), Vec3(0, 0, k * (a + gap)));
      b.velocity = Vec3(0, 0, -k * v);
      b.fracture_energy = 1e12;  // unbreakable: the measure only
      lane.add(b);
    }
    while (lane.events().empty() && lane.time() < 1e-3) lane.step(1.0);
    if (lane.events().empty()) return 1.0;
    const sim::ContactEvent& e = lane.events().front();
    worst = std::max({worst, std::abs(e.specific_energy_a - exact) / exact, std::abs(e.specific_energy_b - exact) / exact});
  }
  return worst;
}

FollowStats totals(const std::vector<FollowStats>& v) {
  FollowStats t;
  for (const FollowStats& f : v) {
    t.secondary_events += f.secondary_events;
    t.secondary_energy += f.secondary_energy;
    t.lane_events.insert(t.lane_events.end(), f.lane_events.begin(), f.lane_events.end());
    t.lane_energy.insert(t.lane_energy.end(), f.lane_energy.begin(), f.lane_energy.end());
    t.rebreaks += f.rebreaks;
    t.kinetic_end += f.kinetic_end;
    t.created += f.created;
    t.impact += f.impact;
    t.mass_error = std::max(t.mass_error, f.mass_error);
    t.face_on_error = std::max(t.face_on_error, f.face_on_error);
    t.steps += f.steps;
    t.cpu += f.cpu;
    t.broken_first += f.broken_first;
    t.wall = f.wall;
  }
  return t;
}

std::vector<std::vector<double>> repeat_followup(const std::vector<FollowConfig>& grid, size_t count, int repeats,
                                                 std::vector<FollowStats>& first,
                                                 const std::function<std::vector<FollowStats>(const sim::SimSettings&)>& follow,
                                                 const std::function<void(int, const std::string&)>& progress) {
  if (repeats < 1) throw InputError("--repeats: must be at least 1");
  if (first.size() != grid.size() || count > grid.size()) {
    throw std::invalid_argument("repeat_followup: one first run per setting, and at most as many settings to repeat");
  }
  std::vector<std::vector<double>> cpu_runs(grid.size());
  for (size_t i = 0; i < grid.size(); ++i) cpu_runs[i].push_back(first[i].cpu);
  for (int r = 2; r <= repeats; ++r) {
    for (size_t i = 0; i < count; ++i) {
      if (progress) progress(r, grid[i].name);
      const FollowStats t = totals(follow(grid[i].settings));
      const FollowStats& t0 = first[i];
      if (t.steps != t0.steps || t.secondary_events != t0.secondary_events || t.secondary_energy != t0.secondary_energy ||
          t.kinetic_end != t0.kinetic_end || t.rebreaks != t0.rebreaks) {
        throw std::runtime_error("study --followup: a repeated run of '" + grid[i].name +
                                 "' did not reproduce the first run's results (nondeterminism)");
      }
      cpu_runs[i].push_back(t.cpu);
    }
  }
  for (size_t i = 0; i < count; ++i) first[i].cpu = median(cpu_runs[i]);
  return cpu_runs;
}

FollowErrors compare(const std::vector<FollowStats>& a, const std::vector<FollowStats>& ref) {
  FollowErrors e;
  using namespace followup_tolerance;
  auto rel = [](double x, double r) { return std::abs(x - r) / std::max(std::abs(r), 1e-300); };
  for (size_t m = 0; m < a.size(); ++m) {
    for (size_t k = 0; k < a[m].passing.size(); ++k) e.psd = std::max(e.psd, std::abs(a[m].passing[k] - ref[m].passing[k]));
  }
  const FollowStats t = totals(a), r = totals(ref);
  e.events = rel(t.secondary_events, r.secondary_events);
  e.energy = rel(t.secondary_energy, r.secondary_energy);
  e.events_noise = e.energy_noise = NAN;  // unknown unless the drops pair up
  if (t.lane_events.size() == r.lane_events.size()) {
    double de2 = 0, dj2 = 0;
    for (size_t i = 0; i < t.lane_events.size(); ++i) {
      de2 += std::pow(t.lane_events[i] - r.lane_events[i], 2);
      dj2 += std::pow(t.lane_energy[i] - r.lane_energy[i], 2);
    }
    e.events_noise = std::sqrt(de2) / std::max(1.0 * r.secondary_events, 1e-300);
    e.energy_noise = std::sqrt(dj2) / std::max(r.secondary_energy, 1e-300);
  }
  e.rebreaks = std::abs(t.rebreaks - r.rebreaks) / std::max(4.0, 1.0 * r.rebreaks);
  e.kinetic = rel(t.kinetic_end, r.kinetic_end);
  e.created = t.created / t.impact;
  e.face_on = t.face_on_error;
  e.normalised = std::max({e.psd / kTolPsdPoints, e.events / kTolSecondaryEvents, e.energy / kTolSecondaryEnergy,
                           e.rebreaks / kTolRebreaks, e.kinetic / kTolKinetic, e.created / kTolCreated, e.face_on / kTolFaceOn});
  return e;
}

std::vector<Config> default_grid() {
  const sim::SimSettings d;
  std::vector<Config> grid;
  grid.push_back({"default", d, 2});
  auto vary = [&](const std::string& name, auto set) {
    Config c{name, d, 2};
    set(c.settings);
    grid.push_back(c);
  };
  for (double f : {0.005, 0.02, 0.05}) {
    vary("max_motion_fraction=" + std::to_string(f).substr(0, 5), [f](sim::SimSettings& s) { s.max_motion_fraction = f; });
  }
  vary("d_min=0.5mm", [](sim::SimSettings& s) { s.d_min = 0.5e-3; });
  for (int v : {16, 24}) {
    vary("max_hull_vertices=" + std::to_string(v), [v](sim::SimSettings& s) { s.max_hull_vertices = v; });
  }
  for (int it : {20, 50}) {
    vary("solver_iterations=" + std::to_string(it), [it](sim::SimSettings& s) { s.solver_iterations = it; });
  }
  grid.push_back({"threads=1", d, 1});
  return grid;
}

namespace {
// `s` with every step bound ten times smaller: the motion fraction, the cap and the free step.
sim::SimSettings steps_over_ten(sim::SimSettings s) {
  s.max_motion_fraction /= 10;
  s.max_time_step /= 10;
  s.max_free_time_step /= 10;
  return s;
}
}  // namespace

Config reference_config() {
  // Reference for the rebound: ten times smaller steps.
  return {"reference (steps / 10)", steps_over_ten(sim::SimSettings{}), 2};
}

std::vector<FollowConfig> default_followup_grid() {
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
  vary("anvil_normal_approach=" + std::string(d.anvil_normal_approach ? "false" : "true"),
       [](sim::SimSettings& s) { s.anvil_normal_approach = !s.anvil_normal_approach; });
  vary("refine_gaps=" + std::string(d.refine_gaps ? "false" : "true"),
       [](sim::SimSettings& s) { s.refine_gaps = !s.refine_gaps; });
  vary("axis_closing_rate=" + std::string(d.axis_closing_rate ? "false" : "true"),
       [](sim::SimSettings& s) { s.axis_closing_rate = !s.axis_closing_rate; });
  vary("broadphase_prediction=0 (Bullet's default)", [](sim::SimSettings& s) { s.broadphase_prediction = 0.0; });
  vary("broadphase_prediction=1", [](sim::SimSettings& s) { s.broadphase_prediction = 1.0; });
  vary("broadphase_swept_boxes=true (Bullet's default)", [](sim::SimSettings& s) { s.broadphase_swept_boxes = true; });
  vary("max_time_step=1us", [](sim::SimSettings& s) { s.max_time_step = 1e-6; });
  vary("max_time_step=5us", [](sim::SimSettings& s) { s.max_time_step = 5e-6; });
  vary("no free-flight steps (max_free_time_step = max_time_step)",
       [](sim::SimSettings& s) { s.max_free_time_step = s.max_time_step; });
  vary("max_free_time_step=200us", [](sim::SimSettings& s) { s.max_free_time_step = 200e-6; });
  vary("event_point=impulse", [](sim::SimSettings& s) { s.event_point = sim::EventPoint::Impulse; });
  vary("skip_band_pairs=" + std::string(d.skip_band_pairs ? "false" : "true"),
       [](sim::SimSettings& s) { s.skip_band_pairs = !s.skip_band_pairs; });
  vary("body_frame_axes=" + std::string(d.body_frame_axes ? "false" : "true"),
       [](sim::SimSettings& s) { s.body_frame_axes = !s.body_frame_axes; });
  vary("previous default (1 us cap, no free-flight steps, narrowphase in the band)", [](sim::SimSettings& s) {
    s.max_time_step = 1e-6;
    s.max_free_time_step = 1e-6;
    s.skip_band_pairs = false;
    s.body_frame_axes = false;
  });
  vary("fragment_hull_vertices=16", [](sim::SimSettings& s) { s.fragment_hull_vertices = 16; });
  vary("fragment_hull_vertices=20", [](sim::SimSettings& s) { s.fragment_hull_vertices = 20; });
  vary("fragment_hull_vertices=48", [](sim::SimSettings& s) { s.fragment_hull_vertices = 48; });
  vary("solver_iterations=50", [](sim::SimSettings& s) { s.solver_iterations = 50; });
  return grid;
}

sim::SimSettings followup_reference(const sim::SimSettings& s) {
  sim::SimSettings rs = steps_over_ten(s);
  // The reference takes the stricter of each step-bound choice: the anvil closes a body's gap
  // at its full speed (not only its downward speed), no gap is refined beyond the bounding
  // spheres and the separation cache and no pair in the contact band skips the narrowphase,
  // so no setting under study is its own reference.
  rs.anvil_normal_approach = false;
  rs.refine_gaps = false;
  rs.axis_closing_rate = false;
  rs.skip_band_pairs = false;        // Bullet's narrowphase on every pair inside the contact band
  rs.broadphase_prediction = 0.0;    // Bullet's broadphase as it comes (the tenth pass's reference, bit for bit)
  rs.broadphase_swept_boxes = true;  // with its swept boxes
  return rs;
}

sim::SimSettings followup_reference_perturbed(const sim::SimSettings& s) {
  sim::SimSettings rs = followup_reference(s);
  rs.max_time_step *= 0.97;
  return rs;
}

}  // namespace breaksim::study
