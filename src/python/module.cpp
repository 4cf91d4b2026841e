// The extension module breaksim._breaksim (pybind11): thin bindings of the C++ libraries. The
// Python package breaksim (breaksim/__init__.py) builds the user-facing API on top of it.
//
// Rules kept here: SI units everywhere; the GIL is released while C++ runs; long runs go on a
// worker thread so that the calling thread can notice Ctrl-C and ask the lanes to stop; every
// C++ exception becomes a Python exception (InputError -> breaksim.InputError, a ValueError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cstring>
#include <exception>
#include <future>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/geometry.hpp"
#include "core/size_distribution.hpp"
#include "core/stop.hpp"
#include "fragmenter/fragmenter.hpp"
#include "model/tavares.hpp"
#include "python/results.hpp"
#include "scene/drop_scene.hpp"
#include "scene/fragment_job.hpp"
#include "scene/materials.hpp"
#include "sim/drop.hpp"

namespace py = pybind11;
using namespace breaksim;

namespace breaksim::python {

// pybind11 2.10's py::vectorize cannot pass a const reference through (it takes its address as
// void*), so the vectorised model functions take the material by value: one copy per call.

// Runs `fn` on a worker thread with the GIL released; the calling thread wakes every 50 ms to
// check for signals (Ctrl-C) and, on one, asks the run to stop, waits for it and re-raises.
template <class F>
auto run_interruptibly(F&& fn) -> decltype(fn()) {
  using R = decltype(fn());
  clear_stop();
  std::packaged_task<R()> task(std::forward<F>(fn));
  std::future<R> result = task.get_future();
  std::thread worker(std::move(task));
  bool interrupted = false;
  for (;;) {
    bool ready = false;
    {
      py::gil_scoped_release release;
      ready = result.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
    }
    if (ready) break;
    if (!interrupted && PyErr_CheckSignals() != 0) {
      interrupted = true;  // the Python error (KeyboardInterrupt) stays set until we return
      request_stop();
    }
  }
  worker.join();
  if (interrupted) {
    clear_stop();
    throw py::error_already_set();
  }
  return result.get();
}

// A Python object (dict, list, str, bool, int, float) as a TOML node, for scene dicts.
toml::table to_toml_table(const py::dict& d, const std::string& where);

void insert_toml(toml::table& t, const std::string& key, const py::handle& v, const std::string& where) {
  const std::string here = where.empty() ? key : where + "." + key;
  if (py::isinstance<py::bool_>(v)) {
    t.insert_or_assign(key, v.cast<bool>());
  } else if (py::isinstance<py::int_>(v)) {
    t.insert_or_assign(key, v.cast<long long>());
  } else if (py::isinstance<py::float_>(v)) {
    t.insert_or_assign(key, v.cast<double>());
  } else if (py::isinstance<py::str>(v)) {
    t.insert_or_assign(key, v.cast<std::string>());
  } else if (py::isinstance<py::dict>(v)) {
    t.insert_or_assign(key, to_toml_table(v.cast<py::dict>(), here));
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::isinstance<py::array>(v)) {
    toml::array a;
    for (const py::handle& item : v) {
      if (py::isinstance<py::bool_>(item)) {
        a.push_back(item.cast<bool>());
      } else if (py::isinstance<py::int_>(item)) {
        a.push_back(item.cast<long long>());
      } else if (py::isinstance<py::str>(item)) {
        a.push_back(item.cast<std::string>());
      } else {
        try {
          a.push_back(item.cast<double>());
        } catch (const py::cast_error&) {
          throw InputError(here + ": list items must be numbers or strings");
        }
      }
    }
    t.insert_or_assign(key, std::move(a));
  } else {
    try {
      t.insert_or_assign(key, v.cast<double>());  // numpy scalars
    } catch (const py::cast_error&) {
      throw InputError(here + ": unsupported value of type " + std::string(py::str(py::type::of(v).attr("__name__"))));
    }
  }
}

toml::table to_toml_table(const py::dict& d, const std::string& where) {
  toml::table t;
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k)) throw InputError((where.empty() ? "scene" : where) + ": keys must be strings");
    insert_toml(t, k.cast<std::string>(), v, where);
  }
  return t;
}

// A scene from a dict with the scene file's keys; relative paths start from `base_dir`.
scene::DropScene scene_from_dict(const py::dict& d, const std::string& where, const std::string& base_dir) {
  std::ostringstream text;
  text << to_toml_table(d, "");
  return scene::parse_drop_scene(text.str(), where, base_dir);
}

py::array_t<double> vec3_array(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = v[i][k];
  return a;
}

py::dict fragment_dict(const scene::PreparedFragment& p, const fragmenter::FragmentResult& r,
                       const fragmenter::PsdComparison& c) {
  const auto n = static_cast<py::ssize_t>(r.fragments.size());
  py::array_t<double> volumes(n), masses(n), sieve(n), planned(n), centroids({n, py::ssize_t{3}}),
      inertias({n, py::ssize_t{3}, py::ssize_t{3}});
  py::list vertices, faces;
  auto vol = volumes.mutable_unchecked<1>();
  auto mas = masses.mutable_unchecked<1>();
  auto sie = sieve.mutable_unchecked<1>();
  auto pla = planned.mutable_unchecked<1>();
  auto cen = centroids.mutable_unchecked<2>();
  auto ine = inertias.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const fragmenter::Fragment& f = r.fragments[static_cast<size_t>(i)];
    vol(i) = f.volume;
    mas(i) = f.mass;
    sie(i) = f.sieve_size;
    pla(i) = f.planned_size;
    for (int a = 0; a < 3; ++a) {
      cen(i, a) = f.centroid[a];
      for (int b = 0; b < 3; ++b) ine(i, a, b) = f.inertia(a, b);
    }
    vertices.append(vec3_array(f.cell.vertices));
    py::list fl;
    for (const auto& face : f.cell.faces) fl.append(array_of(face));
    faces.append(fl);
  }
  py::dict fines;
  fines["sizes"] = array_of(r.fines.sizes);
  fines["masses"] = array_of(r.fines.masses);
  fines["volume"] = r.fines.volume;
  fines["mass"] = r.fines.mass;
  fines["lumped_mass"] = r.fines.lumped_mass;
  fines["lumped_cells"] = r.fines.lumped_cells;
  py::dict psd;
  psd["sieves"] = array_of(c.sieves);
  psd["target"] = array_of(c.target);
  psd["passing"] = array_of(c.passing);
  psd["resolved_target"] = array_of(c.resolved_target);
  psd["resolved_passing"] = array_of(c.resolved_passing);
  psd["max_error"] = c.max_error;
  psd["max_resolved_error"] = c.max_resolved_error;
  psd["t10_target"] = c.t10_target;
  psd["t10"] = c.t10;
  py::dict stats;
  stats["cells"] = r.stats.cells;
  stats["empty_cells"] = r.stats.empty_cells;
  stats["tessellations"] = r.stats.tessellations;
  stats["levels"] = r.stats.levels;
  stats["plane_cuts"] = r.stats.plane_cuts;
  stats["tessellation_equivalents"] = r.stats.tessellation_equivalents;
  stats["max_volume_error"] = r.stats.max_volume_error;
  py::dict out;
  out["material"] = p.material.name;
  out["size"] = p.size;
  out["t10_target"] = p.t10;
  out["d_min"] = p.settings.d_min;
  out["seed"] = p.request.seed;
  out["parent_volume"] = r.parent_volume;
  out["parent_mass"] = r.parent_mass;
  out["parent_size"] = r.parent_size;
  out["volumes"] = volumes;
  out["masses"] = masses;
  out["centroids"] = centroids;
  out["inertias"] = inertias;
  out["sieve_sizes"] = sieve;
  out["planned_sizes"] = planned;
  out["vertices"] = vertices;
  out["faces"] = faces;
  out["fines"] = fines;
  out["psd"] = psd;
  out["stats"] = stats;
  out["warning"] = p.warning;
  return out;
}

}  // namespace breaksim::python

PYBIND11_MODULE(_breaksim, m) {
  using namespace breaksim::python;
  m.doc() = "breaksim C++ core (use the package breaksim, not this module)";

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<EnvironmentError> env_error(m, "EnvironmentFailure", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const EnvironmentError& e) {
      env_error(e.what());
    }
  });

  // --- materials -------------------------------------------------------------------------
  py::class_<model::Material>(m, "Material", "Material parameters of the Tavares model (Table 1), SI units")
      .def(py::init<>())
      .def_readwrite("name", &model::Material::name)
      .def_readwrite("gamma", &model::Material::gamma, "damage accumulation coefficient (eq. 4)")
      .def_readwrite("sigma2", &model::Material::sigma2, "variance of ln E* (eq. 1)")
      .def_readwrite("A", &model::Material::A, "maximum t10, mass % (eq. 6)")
      .def_readwrite("b_prime", &model::Material::b_prime, "b' (eq. 6)")
      .def_readwrite("E_inf", &model::Material::E_inf, "E_inf (eq. 3), J/kg")
      .def_readwrite("d0", &model::Material::d0, "d0 (eq. 3), m")
      .def_readwrite("phi", &model::Material::phi, "phi (eq. 3)")
      .def_readwrite("emax_ratio", &model::Material::emax_ratio, "Emax / E50 (eq. 2)")
      .def_readwrite("alpha", &model::Material::alpha, "alpha_n of eq. 9 for n = 1.2, 1.5, 2, 4, 25, 50, 75")
      .def_readwrite("beta", &model::Material::beta, "beta_n of eq. 9")
      .def_readwrite("density", &model::Material::density, "kg/m^3")
      .def_readwrite("youngs_modulus", &model::Material::youngs_modulus, "Pa")
      .def_readwrite("poisson_ratio", &model::Material::poisson_ratio, "dimensionless")
      .def("__repr__", [](const model::Material& x) { return "<breaksim.Material '" + x.name + "'>"; });
  m.def("load_material", &scene::load_material, py::arg("name_or_path"));
  m.def("check_material", &scene::check_material, py::arg("material"), py::arg("where") = "material");
  m.def("material_presets", &scene::material_presets);
  m.attr("TN_SIZES") = py::cast(std::vector<double>(model::kTnSizes.begin(), model::kTnSizes.end()));

  // --- the model, vectorised over numpy arrays (element-wise calls of the C++ functions) ----
  py::enum_<model::E50bReading>(m, "E50bReading")
      .value("EXACT", model::E50bReading::Exact)
      .value("LITERAL_EQ7", model::E50bReading::LiteralEq7);
  py::enum_<model::ProgenyModel>(m, "ProgenyModel")
      .value("INCOMPLETE_BETA", model::ProgenyModel::IncompleteBeta)
      .value("GAUDIN_SCHUHMANN", model::ProgenyModel::GaudinSchuhmann);
  m.def("e50", py::vectorize([](model::Material m_, double L) { return model::e50(m_, L); }), py::arg("material"),
        py::arg("size"));
  m.def("emax", py::vectorize([](model::Material m_, double L) { return model::emax(m_, L); }), py::arg("material"),
        py::arg("size"));
  m.def("breakage_probability",
        py::vectorize([](model::Material m_, double L, double E) { return model::breakage_probability(m_, L, E); }),
        py::arg("material"), py::arg("size"), py::arg("energy"));
  m.def("energy_at_probability",
        py::vectorize([](model::Material m_, double L, double P) { return model::energy_at_probability(m_, L, P); }),
        py::arg("material"), py::arg("size"), py::arg("probability"));
  m.def("fracture_energy_from_uniform",
        py::vectorize([](model::Material m_, double L, double u) { return model::fracture_energy_from_uniform(m_, L, u); }),
        py::arg("material"), py::arg("size"), py::arg("u"));
  m.def("damage", py::vectorize(&model::damage), py::arg("gamma"), py::arg("ratio"));
  m.def(
      "apply_impact",
      [](double gamma, double threshold, double energy) {
        const model::ImpactOutcome o = model::apply_impact(gamma, threshold, energy);
        return py::make_tuple(o.broke, o.damage, o.threshold);
      },
      py::arg("gamma"), py::arg("threshold"), py::arg("energy"));
  m.def("e50b",
        py::vectorize([](model::Material m_, double L, double E, model::E50bReading r) { return model::e50b(m_, L, E, r); }),
        py::arg("material"), py::arg("size"), py::arg("energy"), py::arg("reading"));
  m.def("t10",
        py::vectorize([](model::Material m_, double L, double E, model::E50bReading r) { return model::t10(m_, L, E, r); }),
        py::arg("material"), py::arg("size"), py::arg("energy"), py::arg("reading"));
  m.def(
      "tn",
      [](const model::Material& mat, py::array_t<double, py::array::forcecast> t10) {
        std::vector<py::ssize_t> shape(t10.shape(), t10.shape() + t10.ndim());
        shape.push_back(static_cast<py::ssize_t>(model::kTnSizes.size()));
        py::array_t<double> out(shape);
        const double* in = t10.data();
        double* o = out.mutable_data();
        for (py::ssize_t i = 0; i < t10.size(); ++i) {
          const auto v = model::tn_all(mat, in[i]);
          for (size_t k = 0; k < v.size(); ++k) o[static_cast<size_t>(i) * v.size() + k] = v[k];
        }
        return out;
      },
      py::arg("material"), py::arg("t10"));
  m.def("gaudin_schuhmann_exponent", py::vectorize(&model::gaudin_schuhmann_exponent), py::arg("t10"));

  py::class_<SizeDistribution>(m, "SizeDistribution", "Cumulative mass distribution: mass % passing a size (m)")
      .def(py::init<std::vector<double>, std::vector<double>, double>(), py::arg("sizes"), py::arg("passing"),
           py::arg("tail_exponent") = -1.0)
      .def("passing", py::vectorize([](SizeDistribution d, double x) { return d.passing(x); }), py::arg("size"))
      .def("size_at", py::vectorize([](SizeDistribution d, double p) { return d.size_at(p); }), py::arg("passing"))
      .def_property_readonly("top_size", &SizeDistribution::top_size)
      .def_property_readonly("tail_exponent", &SizeDistribution::tail_exponent)
      .def_property_readonly("sizes", [](const SizeDistribution& s) { return array_of(s.sizes()); })
      .def_property_readonly("passings", [](const SizeDistribution& s) { return array_of(s.passings()); });
  m.def("progeny_distribution", &model::progeny_distribution, py::arg("material"), py::arg("size"), py::arg("t10"),
        py::arg("model"));

  // --- the fragmenter ----------------------------------------------------------------------
  m.def(
      "fragment",
      [](const std::string& material, double size, std::optional<double> energy, std::optional<double> t10,
         const std::string& mesh, double d_min, std::optional<std::vector<double>> impact, std::uint64_t seed,
         std::optional<py::dict> settings) {
        scene::FragmentJob job;
        if (settings) {
          py::dict wrapped;
          wrapped["fragmenter"] = *settings;
          std::ostringstream text;
          text << to_toml_table(wrapped, "");
          job.settings = scene::parse_fragmenter_settings(text.str(), "settings");
        }
        job.material = material;
        job.size = size;
        job.energy = energy;
        job.t10 = t10;
        job.mesh = mesh;
        job.d_min = d_min;
        if (impact) {
          if (impact->size() != 3) throw InputError("--impact: expected x,y,z (unit: m)");
          job.impact = Vec3((*impact)[0], (*impact)[1], (*impact)[2]);
        }
        job.seed = seed;
        struct Out {
          scene::PreparedFragment p;
          fragmenter::FragmentResult r;
          fragmenter::PsdComparison c;
        };
        auto out = run_interruptibly([&] {
          Out o{scene::prepare_fragment(job), {}, {}};
          o.r = fragmenter::fragment(o.p.request, o.p.settings);
          o.c = fragmenter::compare_psd(o.r, o.p.request.target, o.p.settings.d_min,
                                        fragmenter::fine_sieves(o.p.size, o.p.settings.d_min));
          return o;
        });
        return fragment_dict(out.p, out.r, out.c);
      },
      py::arg("material"), py::arg("size"), py::arg("energy"), py::arg("t10"), py::arg("mesh"), py::arg("d_min"),
      py::arg("impact"), py::arg("seed"), py::arg("settings"));

  // --- simulations -------------------------------------------------------------------------
  m.def(
      "drop",
      [](const py::dict& scene_dict, const std::string& where, const std::string& base_dir, int threads, bool allow_long_run) {
        scene::DropScene sc = scene_from_dict(scene_dict, where, base_dir);
        scene::check_run_length(sc.spec, allow_long_run, "allow_long_run");
        auto r = run_interruptibly([&] { return sim::run_drop(sc.spec, threads); });
        return drop_dict(sc, r);
      },
      py::arg("scene"), py::arg("where"), py::arg("base_dir"), py::arg("threads"), py::arg("allow_long_run"));
  bind_studies(m, &scene_from_dict, [](const std::function<void()>& job) {
    run_interruptibly([&] {
      job();
      return 0;
    });
  });
  m.def(
      "scene_summary",
      [](const py::dict& scene_dict, const std::string& where, const std::string& base_dir) {
        return scene_dict_summary(scene_from_dict(scene_dict, where, base_dir));
      },
      py::arg("scene"), py::arg("where"), py::arg("base_dir"));
}
