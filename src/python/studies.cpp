// Bindings of the experiments (src/study): validate and study, and the drop's progeny PSD.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <variant>

#include "core/error.hpp"
#include "model/tavares.hpp"
#include "python/results.hpp"
#include "scene/drop_scene.hpp"
#include "scene/materials.hpp"
#include "study/progeny.hpp"
#include "study/settings_study.hpp"
#include "study/validation.hpp"

namespace py = pybind11;

namespace breaksim::python {

py::dict psd_dict(const scene::DropScene& sc, const sim::DropResult& r) {
  const study::ProgenyPsd p = study::progeny_psd(sc, r);
  py::dict d;
  d["sieves"] = array_of(p.sieves);
  d["model_passing"] = array_of(p.model_passing);
  d["passing"] = array_of(p.passing);
  d["resolved"] = array_of(p.resolved);
  d["standard_error"] = array_of(p.standard_error);
  d["max_error_points"] = p.max_error_points;
  d["consistent"] = p.consistent;
  d["t10"] = p.t10;
  d["t10_resolved"] = p.t10_resolved;
  d["broken"] = p.broken;
  return d;
}

namespace {

// The rows of one material: a column per EnergyRow field (the CSV's names), the progeny
// distributions as (energies x sieves) arrays.
py::dict material_dict(const study::MaterialResult& res, const model::Material& m, double size) {
  py::dict rows;
  for (const study::EnergyColumn& c : study::energy_columns()) {
    std::vector<double> dv;
    std::vector<std::int64_t> iv;
    std::vector<std::uint64_t> uv;
    std::vector<std::uint8_t> bv;
    int kind = -1;
    for (const study::EnergyRow& r : res.rows) {
      const auto v = c.value(r);
      kind = static_cast<int>(v.index());
      std::visit(
          [&](auto x) {
            using T = decltype(x);
            if constexpr (std::is_same_v<T, double>) dv.push_back(x);
            if constexpr (std::is_same_v<T, int>) iv.push_back(x);
            if constexpr (std::is_same_v<T, bool>) bv.push_back(x);
            if constexpr (std::is_same_v<T, std::uint64_t>) uv.push_back(x);
          },
          v);
    }
    py::object col;
    if (kind == 0 || kind < 0) col = array_of(dv);
    if (kind == 1) col = array_of(iv);
    if (kind == 2) col = array_of(bv).attr("astype")("bool");
    if (kind == 3) col = array_of(uv);
    rows[c.csv_key] = col;
  }
  const size_t n = res.rows.size(), k = n ? res.rows.front().sieves.size() : 0;
  py::array_t<double> model({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(k)}),
      passing({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(k)});
  auto mm = model.mutable_unchecked<2>();
  auto pp = passing.mutable_unchecked<2>();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < k; ++j) {
      const auto& r = res.rows[i];
      mm(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = j < r.model_passing.size() ? r.model_passing[j] : NAN;
      pp(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j)) = j < r.passing.size() ? r.passing[j] : NAN;
    }
  }
  const study::PooledPsdGap gap = study::pooled_psd_gap(res);
  py::dict d;
  d["material"] = res.material;
  d["E50"] = model::e50(m, size);
  d["rows"] = rows;
  d["sieves"] = n ? array_of(res.rows.front().sieves) : array_of(std::vector<double>{});
  d["model_passing"] = model;
  d["passing"] = passing;
  d["pooled_psd_gap_points"] = gap.gap_points;
  d["pooled_broken"] = gap.broken;
  return d;
}

py::dict errors_dict(const std::vector<std::string>& names, const std::vector<study::Errors>& es,
                     const std::vector<int>& threads) {
  std::vector<double> wall, dev, t10, psd, reb, rerr, mass, norm;
  for (const auto& e : es) {
    wall.push_back(e.wall);
    dev.push_back(e.breakage_deviation);
    t10.push_back(e.t10_error);
    psd.push_back(e.psd_gap);
    reb.push_back(e.rebound);
    rerr.push_back(e.rebound_error);
    mass.push_back(e.mass_error);
    norm.push_back(e.normalised);
  }
  py::dict d;
  d["config"] = names;
  d["threads"] = array_of(threads);
  d["wall_seconds"] = array_of(wall);
  d["breakage_deviation"] = array_of(dev);
  d["t10_error_points"] = array_of(t10);
  d["max_psd_gap_points"] = array_of(psd);
  d["rebound_energy_ratio"] = array_of(reb);
  d["rebound_error"] = array_of(rerr);
  d["mass_error_relative"] = array_of(mass);
  d["normalised_error"] = array_of(norm);
  return d;
}

py::dict follow_dict(const std::vector<std::string>& names, const std::vector<study::FollowStats>& st,
                     const std::vector<study::FollowErrors>& er) {
  std::vector<double> wall, cpu, sec_e, kin, created, mass, epsd, eev, een, ereb, ekin, ecr, norm, nev, nen, face;
  std::vector<int> broken, sec, reb;
  std::vector<std::uint64_t> steps;
  for (size_t i = 0; i < st.size(); ++i) {
    const auto& s = st[i];
    wall.push_back(s.wall);
    cpu.push_back(s.cpu);
    broken.push_back(s.broken_first);
    steps.push_back(s.steps);
    sec.push_back(s.secondary_events);
    sec_e.push_back(s.secondary_energy);
    reb.push_back(s.rebreaks);
    kin.push_back(s.kinetic_end);
    created.push_back(s.created);
    mass.push_back(s.mass_error);
    const auto& e = er[i];
    epsd.push_back(e.psd);
    eev.push_back(e.events);
    een.push_back(e.energy);
    nev.push_back(e.events_noise);
    nen.push_back(e.energy_noise);
    ereb.push_back(e.rebreaks);
    ekin.push_back(e.kinetic);
    ecr.push_back(e.created);
    face.push_back(s.face_on_error);
    norm.push_back(e.normalised);
  }
  py::dict d;
  d["config"] = names;
  d["wall_seconds"] = array_of(wall);
  d["cpu_seconds"] = array_of(cpu);
  d["broken_first_impact"] = array_of(broken);
  d["steps"] = array_of(steps);
  d["secondary_events"] = array_of(sec);
  d["secondary_energy"] = array_of(sec_e);
  d["rebreaks"] = array_of(reb);
  d["kinetic_energy_end"] = array_of(kin);
  d["energy_created"] = array_of(created);
  d["mass_error_relative"] = array_of(mass);
  d["psd_error_points"] = array_of(epsd);
  d["secondary_events_error"] = array_of(eev);
  d["secondary_energy_error"] = array_of(een);
  d["secondary_events_noise"] = array_of(nev);
  d["secondary_energy_noise"] = array_of(nen);
  d["rebreaks_error"] = array_of(ereb);
  d["kinetic_error"] = array_of(ekin);
  d["energy_created_ratio"] = array_of(ecr);
  d["face_on_error"] = array_of(face);
  d["normalised_error"] = array_of(norm);
  return d;
}

}  // namespace

void bind_studies(py::module_& m, SceneFromDict scene_from_dict, Interruptible run) {
  m.def(
      "validate",
      [scene_from_dict, run](const py::dict& scene_dict, const std::string& where, const std::string& base_dir,
                             const std::vector<std::string>& materials, const std::vector<double>& energies, int energy_count,
                             int particles, std::uint64_t seed, bool follow, const std::string& contact_energy, int threads,
                             bool allow_long_run) {
        scene::DropScene base = scene_from_dict(scene_dict, where, base_dir);
        base.spec.seed = seed;
        if (!contact_energy.empty())
          base.spec.settings.contact_energy = scene::parse_contact_energy(contact_energy, "contact_energy");
        const study::ValidationPlan plan =
            study::plan_validation(base, materials, energies, energy_count, particles, follow, allow_long_run);
        std::vector<study::MaterialResult> all;
        run([&] { all = study::run_plan(plan, threads, {}); });
        py::list out;
        for (size_t i = 0; i < all.size(); ++i) out.append(material_dict(all[i], plan.materials[i], base.spec.size));
        return out;
      },
      py::arg("scene"), py::arg("where"), py::arg("base_dir"), py::arg("materials"), py::arg("energies"), py::arg("energy_count"),
      py::arg("particles"), py::arg("seed"), py::arg("follow"), py::arg("contact_energy"), py::arg("threads"),
      py::arg("allow_long_run"));

  m.def(
      "study",
      [scene_from_dict, run](const std::vector<std::string>& materials, int particles, int energy_count, std::uint64_t seed,
                             bool followup, double after, const py::object& configs, int repeats) {
        if (particles < 1 || energy_count < 1) throw InputError("--particles and --energy-count must be at least 1");
        if (materials.empty()) throw InputError("--materials: give at least one material");
        std::vector<model::Material> mats;
        for (const auto& name : materials) mats.push_back(scene::load_material(name));
        // configs: None (the CLI's grid) or {name: settings dict}.
        auto settings_of = [&](const py::handle& d, const std::string& name) {
          py::dict sd;
          sd["settings"] = d;
          return scene_from_dict(sd, "configs." + name, "").spec.settings;
        };
        py::dict out;
        if (repeats != 1 && !followup) throw InputError("--repeats: only with --followup");
        if (!followup) {
          std::vector<study::Config> grid;
          if (configs.is_none()) {
            grid = study::default_grid();
          } else {
            for (const auto& [k, v] : configs.cast<py::dict>()) {
              grid.push_back({k.cast<std::string>(), settings_of(v, k.cast<std::string>()), 2});
            }
          }
          const study::Config ref = study::reference_config();
          study::Errors eref;
          std::vector<study::Errors> res;
          run([&] {
            eref = study::evaluate(mats, ref, particles, energy_count, seed);
            for (const auto& c : grid) {
              study::Errors e = study::evaluate(mats, c, particles, energy_count, seed);
              study::score_against_reference(e, eref);
              res.push_back(e);
            }
          });
          std::vector<std::string> names;
          std::vector<int> th;
          for (const auto& c : grid) {
            names.push_back(c.name);
            th.push_back(c.threads);
          }
          out["configs"] = errors_dict(names, res, th);
          out["reference"] = errors_dict({ref.name}, {eref}, {ref.threads});
          return out;
        }
        if (!(after > 0)) throw InputError("--after: must be positive");
        if (repeats < 1 || repeats > 100) throw InputError("--repeats: must be in [1, 100]");
        std::vector<study::FollowConfig> grid;
        if (configs.is_none()) {
          grid = study::default_followup_grid();
        } else {
          for (const auto& [k, v] : configs.cast<py::dict>()) {
            grid.push_back({k.cast<std::string>(), settings_of(v, k.cast<std::string>())});
          }
        }
        std::vector<study::FollowStats> ref, st;
        std::vector<study::FollowErrors> er;
        std::vector<std::vector<double>> cpu_runs;
        run([&] {
          ref = study::run_followup(mats, study::followup_reference(sim::SimSettings{}), particles, seed, after);
          for (const auto& c : grid) {
            const auto s = study::run_followup(mats, c.settings, particles, seed, after);
            er.push_back(study::compare(s, ref));
            st.push_back(study::totals(s));
          }
          cpu_runs = study::repeat_followup(grid, grid.size(), repeats, st, [&](const sim::SimSettings& s) {
            return study::run_followup(mats, s, particles, seed, after);
          });
        });
        std::vector<std::string> names;
        for (const auto& c : grid) names.push_back(c.name);
        py::dict table = follow_dict(names, st, er);
        table["cpu_seconds_runs"] = cpu_runs;
        out["configs"] = table;
        out["repeats"] = repeats;
        out["reference"] = follow_dict({"reference (step bound / 10)"}, {study::totals(ref)}, {study::FollowErrors{}});
        return out;
      },
      py::arg("materials"), py::arg("particles"), py::arg("energy_count"), py::arg("seed"), py::arg("followup"), py::arg("after"),
      py::arg("configs"), py::arg("repeats"));
}

}  // namespace breaksim::python
