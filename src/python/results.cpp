#include "python/results.hpp"

#include <string>

namespace py = pybind11;

namespace breaksim::python {

py::dict scene_dict_summary(const scene::DropScene& sc) {
  const sim::DropSpec& s = sc.spec;
  py::dict d;
  d["source"] = sc.source;
  d["material"] = s.material.name;
  d["shape"] = sc.shape_name;
  d["size"] = s.size;
  d["count"] = s.count;
  d["energy"] = sc.nominal_energy;
  d["velocity"] = s.impact_velocity;
  d["seed"] = s.seed;
  d["random_orientation"] = s.random_orientation;
  d["time_limit"] = s.time_limit;
  d["after"] = s.after;
  d["d_min"] = s.settings.d_min;
  d["warning"] = sc.warning;
  return d;
}

py::dict drop_dict(const scene::DropScene& sc, const sim::DropResult& r) {
  const size_t n = r.particles.size();
  std::vector<int> lane(n), broken(n), events(n), fragments(n), max_bodies(n);
  std::vector<double> absorbed(n), fracture(n), mass(n), t10_target(n), t10(n), t10_resolved(n), first_impact(n), rebound(n),
      ke_end(n), end_time(n);
  std::vector<std::uint64_t> steps(n), hashes(n);
  std::vector<int> prog_particle, fines_particle;
  std::vector<double> prog_size, prog_mass, fines_size, fines_mass;
  for (size_t i = 0; i < n; ++i) {
    const sim::DropParticle& p = r.particles[i];
    lane[i] = p.lane;
    broken[i] = p.broken;
    events[i] = p.events;
    fragments[i] = p.fragments;
    max_bodies[i] = p.max_bodies;
    absorbed[i] = p.absorbed_specific_energy;
    fracture[i] = p.fracture_energy;
    mass[i] = p.mass;
    t10_target[i] = p.t10_target;
    t10[i] = p.t10;
    t10_resolved[i] = p.t10_resolved;
    first_impact[i] = p.first_impact_time;
    rebound[i] = p.rebound_energy_ratio;
    ke_end[i] = p.kinetic_energy_end;
    end_time[i] = p.end_time;
    steps[i] = p.steps;
    hashes[i] = p.state_hash;
    for (size_t k = 0; k < p.progeny_sizes.size(); ++k) {
      prog_particle.push_back(p.lane);
      prog_size.push_back(p.progeny_sizes[k]);
      prog_mass.push_back(p.progeny_masses[k]);
    }
    for (size_t k = 0; k < p.fines_sizes.size(); ++k) {
      fines_particle.push_back(p.lane);
      fines_size.push_back(p.fines_sizes[k]);
      fines_mass.push_back(p.fines_masses[k]);
    }
  }
  py::dict particles;
  particles["lane"] = array_of(lane);
  particles["broken"] = array_of(broken).attr("astype")("bool");
  particles["events"] = array_of(events);
  particles["absorbed_specific_energy"] = array_of(absorbed);
  particles["fracture_energy"] = array_of(fracture);
  particles["mass"] = array_of(mass);
  particles["t10_target"] = array_of(t10_target);
  particles["t10"] = array_of(t10);
  particles["t10_resolved"] = array_of(t10_resolved);
  particles["fragments"] = array_of(fragments);
  particles["first_impact_time"] = array_of(first_impact);
  particles["rebound_energy_ratio"] = array_of(rebound);
  particles["kinetic_energy_end"] = array_of(ke_end);
  particles["end_time"] = array_of(end_time);
  particles["steps"] = array_of(steps);
  particles["state_hash"] = array_of(hashes);
  particles["max_bodies"] = array_of(max_bodies);

  py::dict progeny, fines;
  progeny["particle"] = array_of(prog_particle);
  progeny["size"] = array_of(prog_size);
  progeny["mass"] = array_of(prog_mass);
  fines["particle"] = array_of(fines_particle);
  fines["size"] = array_of(fines_size);
  fines["mass"] = array_of(fines_mass);

  std::vector<int> ev_lane, body_a, body_b, broke_a, broke_b;
  std::vector<double> ev_time, speed, energy, se_a, se_b, dba, daa, dbb, dab, t10a, t10b;
  for (size_t l = 0; l < r.events.size(); ++l) {
    for (const sim::ContactEvent& e : r.events[l]) {
      ev_lane.push_back(static_cast<int>(l));
      body_a.push_back(e.body_a);
      body_b.push_back(e.body_b);
      broke_a.push_back(e.broke_a);
      broke_b.push_back(e.broke_b);
      ev_time.push_back(e.time);
      speed.push_back(e.approach_speed);
      energy.push_back(e.energy);
      se_a.push_back(e.specific_energy_a);
      se_b.push_back(e.specific_energy_b);
      dba.push_back(e.damage_before_a);
      daa.push_back(e.damage_after_a);
      dbb.push_back(e.damage_before_b);
      dab.push_back(e.damage_after_b);
      t10a.push_back(e.t10_a);
      t10b.push_back(e.t10_b);
    }
  }
  py::dict ev;
  ev["lane"] = array_of(ev_lane);
  ev["time"] = array_of(ev_time);
  ev["body_a"] = array_of(body_a);
  ev["body_b"] = array_of(body_b);
  ev["approach_speed"] = array_of(speed);
  ev["energy"] = array_of(energy);
  ev["specific_energy_a"] = array_of(se_a);
  ev["specific_energy_b"] = array_of(se_b);
  ev["damage_before_a"] = array_of(dba);
  ev["damage_after_a"] = array_of(daa);
  ev["damage_before_b"] = array_of(dbb);
  ev["damage_after_b"] = array_of(dab);
  ev["broke_a"] = array_of(broke_a).attr("astype")("bool");
  ev["broke_b"] = array_of(broke_b).attr("astype")("bool");
  ev["t10_a"] = array_of(t10a);
  ev["t10_b"] = array_of(t10b);

  int nbroken = 0;
  for (const auto& p : r.particles) nbroken += p.broken;
  py::dict totals;
  totals["particles"] = n;
  totals["broken"] = nbroken;
  totals["initial_mass"] = r.initial_mass;
  totals["body_mass"] = r.body_mass;
  totals["fines_mass"] = r.fines_mass;
  totals["mass_error_relative"] = r.mass_error_relative;
  totals["max_mass_error_relative"] = r.max_mass_error_relative;
  totals["kinetic_energy_created"] = r.kinetic_energy_created;
  totals["impact_energy"] = r.impact_energy;
  totals["steps"] = r.steps;
  totals["state_hash"] = r.state_hash;
  totals["max_bodies"] = r.max_bodies;
  totals["total_bodies_end"] = r.total_bodies_end;
  totals["wall_seconds"] = r.wall_seconds;
  totals["lane_cpu_seconds"] = r.lane_cpu_seconds;
  totals["threads"] = r.threads;

  py::dict out;
  out["scene"] = scene_dict_summary(sc);
  out["particles"] = particles;
  out["progeny"] = progeny;
  out["fines"] = fines;
  out["events"] = ev;
  out["totals"] = totals;
  out["psd"] = psd_dict(sc, r);
  return out;
}

}  // namespace breaksim::python
