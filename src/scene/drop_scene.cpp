#include "scene/drop_scene.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "core/error.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"
#include "scene/toml_reader.hpp"

namespace breaksim::scene {

void set_shape(DropScene& scene, const std::string& name) {
  LoadedShape s = load_shape(name);
  scene.spec.shape = std::move(s.shape);
  scene.shape_name = name;
  scene.warning = s.warning;
}

void apply_impact(DropScene& sc, const ImpactChoice& c, const std::string& where) {
  const int given = c.energy.has_value() + c.velocity.has_value() + c.height.has_value() + c.probability.has_value();
  if (given > 1) throw InputError(where + ": give only one of energy, velocity, height, probability");
  const model::Material& m = sc.spec.material;
  const double L = sc.spec.size;
  double E = sc.nominal_energy;
  if (c.energy) E = *c.energy;
  if (c.velocity) {
    if (!(*c.velocity > 0)) throw InputError(where + ": velocity must be positive");
    E = 0.5 * *c.velocity * *c.velocity;
  }
  if (c.height) {
    if (!(*c.height > 0)) throw InputError(where + ": height must be positive");
    E = sc.spec.settings.gravity * *c.height;
  }
  if (c.probability) {
    if (!(*c.probability > 0 && *c.probability < 1)) throw InputError(where + ": probability must be in (0, 1)");
    E = model::energy_at_probability(m, L, *c.probability);
  }
  const double Emax = model::emax(m, L);
  if (given > 0 || !(sc.nominal_energy > 0)) {
    if (!(E > 0) || !(E < Emax)) {
      std::ostringstream msg;
      msg << where << ": impact energy " << E << " J/kg is outside the model's range (0, " << Emax << ") J/kg for "
          << m.name << " at " << L * 1e3 << " mm";
      throw InputError(msg.str());
    }
  }
  sc.nominal_energy = E;
  sc.spec.impact_velocity = std::sqrt(2.0 * E);
}

namespace {
DropScene make_default_drop_scene() {
  DropScene sc;
  sc.spec.material = load_material("copper_ore");
  sc.spec.size = 5.47e-3;
  sc.spec.count = 48;
  sc.spec.seed = 1;
  set_shape(sc, "ore");
  ImpactChoice c;
  c.probability = 0.5;
  apply_impact(sc, c, "default scene");
  return sc;
}
}  // namespace

DropScene default_drop_scene() {
  static const DropScene cached = make_default_drop_scene();  // built once (mesh and material files)
  return cached;
}

sim::ContactEnergy parse_contact_energy(const std::string& v, const std::string& where) {
  if (v == "effective_mass") return sim::ContactEnergy::EffectiveMass;
  if (v == "centroid") return sim::ContactEnergy::CentroidApproach;
  throw InputError(where + ": expected \"effective_mass\" or \"centroid\"");
}

sim::StepBound parse_step_bound(const std::string& v, const std::string& where) {
  if (v == "approach") return sim::StepBound::Approach;
  if (v == "own_size") return sim::StepBound::OwnSize;
  throw InputError(where + ": expected \"approach\" or \"own_size\"");
}

namespace {

void read_settings(TomlReader& r, sim::SimSettings& s) {
  auto q = [&](const char* key, Dimension d, double& field) {
    if (auto v = r.quantity_opt(key, d)) field = *v;
  };
  auto n = [&](const char* key, double& field) {
    if (auto v = r.number_opt(key)) field = *v;
  };
  auto i = [&](const char* key, int& field, long long lo, long long hi) {
    if (auto v = r.integer_opt(key)) {
      if (*v < lo || *v > hi) {
        throw InputError(r.at(key) + ": must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      field = static_cast<int>(*v);
    }
  };
  q("max_time_step", Dimension::Time, s.max_time_step);
  q("min_time_step", Dimension::Time, s.min_time_step);
  n("max_motion_fraction", s.max_motion_fraction);
  i("solver_iterations", s.solver_iterations, 1, 10000);
  q("solver_tolerance", Dimension::Velocity, s.solver_tolerance);
  n("restitution", s.restitution);
  n("friction", s.friction);
  n("margin_fraction", s.margin_fraction);
  q("restitution_velocity_threshold", Dimension::Velocity, s.restitution_velocity_threshold);
  i("max_hull_vertices", s.max_hull_vertices, 0, 100000);
  q("rest_linear_speed", Dimension::Velocity, s.rest_linear_speed);
  n("rest_angular_speed", s.rest_angular_speed);
  q("rest_time", Dimension::Time, s.rest_time);
  q("min_specific_energy", Dimension::SpecificEnergy, s.min_specific_energy);
  if (auto v = r.string_opt("e50b")) {
    if (*v == "exact") s.e50b_reading = model::E50bReading::Exact;
    else if (*v == "literal") s.e50b_reading = model::E50bReading::LiteralEq7;
    else throw InputError(r.at("e50b") + ": expected \"exact\" or \"literal\"");
  }
  if (auto v = r.string_opt("progeny")) {
    if (*v == "beta") s.progeny_model = model::ProgenyModel::IncompleteBeta;
    else if (*v == "gaudin") s.progeny_model = model::ProgenyModel::GaudinSchuhmann;
    else throw InputError(r.at("progeny") + ": expected \"beta\" or \"gaudin\"");
  }
  if (auto v = r.boolean_opt("inherit_damage")) s.inherit_damage = *v;
  if (auto v = r.boolean_opt("skip_separated_pairs")) s.skip_separated_pairs = *v;
  if (auto v = r.string_opt("step_bound")) s.step_bound = parse_step_bound(*v, r.at("step_bound"));
  if (auto v = r.string_opt("contact_energy")) s.contact_energy = parse_contact_energy(*v, r.at("contact_energy"));
  if (auto v = r.string_opt("spawn_velocity")) {
    if (*v == "post_loading") s.spawn_velocity = sim::SpawnVelocity::PostLoading;
    else if (*v == "pre_impact") s.spawn_velocity = sim::SpawnVelocity::PreImpact;
    else throw InputError(r.at("spawn_velocity") + ": expected \"post_loading\" or \"pre_impact\"");
  }
  n("impact_refinement", s.impact_refinement);
  if (auto v = r.boolean_opt("rebreak")) s.rebreak = *v;
  q("anvil_youngs_modulus", Dimension::Pressure, s.anvil_youngs_modulus);
  n("anvil_poisson_ratio", s.anvil_poisson_ratio);
  q("gravity", Dimension::Acceleration, s.gravity);
  r.reject_unknown();
}

}  // namespace

void validate_settings(const sim::SimSettings& s, const std::string& where) {
  auto bad = [&](const std::string& key, const std::string& what) { throw InputError(where + ": settings." + key + ": " + what); };
  auto finite = [&](const std::string& key, double v) {
    if (!std::isfinite(v)) bad(key, "must be finite");
  };
  for (const auto& [k, v] : std::initializer_list<std::pair<const char*, double>>{
           {"max_time_step", s.max_time_step}, {"min_time_step", s.min_time_step},
           {"max_motion_fraction", s.max_motion_fraction}, {"solver_tolerance", s.solver_tolerance},
           {"restitution", s.restitution}, {"friction", s.friction}, {"margin_fraction", s.margin_fraction},
           {"restitution_velocity_threshold", s.restitution_velocity_threshold},
           {"rest_linear_speed", s.rest_linear_speed}, {"rest_angular_speed", s.rest_angular_speed},
           {"rest_time", s.rest_time}, {"min_specific_energy", s.min_specific_energy}, {"d_min", s.d_min},
           {"impact_refinement", s.impact_refinement}, {"anvil_youngs_modulus", s.anvil_youngs_modulus},
           {"anvil_poisson_ratio", s.anvil_poisson_ratio}, {"gravity", s.gravity}}) {
    finite(k, v);
  }
  if (!(s.max_time_step > 0) || s.max_time_step > 1e-3) bad("max_time_step", "must be in (0, 1 ms]");
  if (!(s.min_time_step >= 1e-13) || s.min_time_step > s.max_time_step) {
    bad("min_time_step", "must be in [1e-13 s, max_time_step]: a smaller step never ends a run");
  }
  if (!(s.max_motion_fraction > 0) || s.max_motion_fraction > 0.5) bad("max_motion_fraction", "must be in (0, 0.5]");
  if (s.solver_iterations < 1 || s.solver_iterations > 10000) bad("solver_iterations", "must be in [1, 10000]");
  if (!(s.solver_tolerance >= 0) || s.solver_tolerance > 1.0) bad("solver_tolerance", "must be in [0, 1] m/s");
  if (!(s.restitution >= 0 && s.restitution <= 1)) bad("restitution", "must be in [0, 1]");
  if (!(s.friction >= 0) || s.friction > 10) bad("friction", "must be in [0, 10]");
  if (!(s.margin_fraction > 0 && s.margin_fraction < 0.1)) bad("margin_fraction", "must be in (0, 0.1)");
  if (!(s.restitution_velocity_threshold >= 0) || s.restitution_velocity_threshold > 10) {
    bad("restitution_velocity_threshold", "must be in [0, 10] m/s");
  }
  if (s.max_hull_vertices != 0 && (s.max_hull_vertices < 8 || s.max_hull_vertices > 100000)) {
    bad("max_hull_vertices", "must be 0 (no cap) or in [8, 100000]");
  }
  if (!(s.rest_linear_speed >= 0)) bad("rest_linear_speed", "must be >= 0");
  if (!(s.rest_angular_speed >= 0)) bad("rest_angular_speed", "must be >= 0");
  if (!(s.rest_time >= 0)) bad("rest_time", "must be >= 0");
  if (!(s.min_specific_energy >= 0)) bad("min_specific_energy", "must be >= 0");
  if (!(s.d_min > 0)) bad("d_min", "must be positive");
  if (!(s.impact_refinement >= 0) || s.impact_refinement > 100) bad("impact_refinement", "must be in [0, 100]");
  if (!(s.anvil_youngs_modulus >= 0)) bad("anvil_youngs_modulus", "must be >= 0 (0 = rigid)");
  if (!(s.anvil_poisson_ratio >= -1 && s.anvil_poisson_ratio < 0.5)) bad("anvil_poisson_ratio", "must be in [-1, 0.5)");
  if (!(s.gravity >= 0) || s.gravity > 1e4) bad("gravity", "must be in [0, 10^4] m/s^2");
}

void validate_run(const sim::DropSpec& spec, const std::string& where) {
  if (spec.count < 1 || spec.count > 100000) throw InputError(where + ": count must be in [1, 100000]");
  if (spec.seed > static_cast<std::uint64_t>(9223372036854775807LL)) throw InputError(where + ": seed must be in [0, 2^63-1]");
  if (!(spec.size > 0) || !(spec.size <= 1.0)) throw InputError(where + ": size must be in (0, 1 m]");
  if (!(spec.time_limit > 0) || !std::isfinite(spec.time_limit)) throw InputError(where + ": time_limit must be positive");
  if (!(spec.after >= 0) || !std::isfinite(spec.after)) throw InputError(where + ": after must be >= 0");
  if (spec.after > spec.time_limit) {
    std::ostringstream m;
    m << where << ": after (" << spec.after << " s) exceeds time_limit (" << spec.time_limit
      << " s): the run would end at time_limit; raise time_limit or shorten after";
    throw InputError(m.str());
  }
}

double estimated_steps(const sim::DropSpec& spec) {
  const double horizon = spec.after > 0 ? std::min(spec.after, spec.time_limit) : spec.time_limit;
  const double v = std::max(spec.impact_velocity, 1e-3);
  const double dt = std::min(spec.settings.max_time_step, spec.settings.max_motion_fraction * spec.size / v);
  return static_cast<double>(spec.count) * std::ceil(horizon / dt);
}

void check_run_length(const sim::DropSpec& spec, bool allow, const std::string& flag) {
  const double n = estimated_steps(spec);
  if (allow || n <= kMaxEstimatedSteps) return;
  std::ostringstream m;
  m << "time_limit/after: the run may take up to " << std::setprecision(3) << n << " steps (" << spec.count
    << " drops, time limit " << spec.time_limit << " s, after " << spec.after << " s), above the bound of "
    << kMaxEstimatedSteps << " (about half an hour); shorten time_limit or after, lower count, or add " << flag;
  throw InputError(m.str());
}

namespace {

// The scene of table `t`; `path` names the source in messages, `base` is the folder that
// relative mesh and material paths start from.
DropScene read_drop_scene(const toml::table& t, const std::string& path, const std::filesystem::path& base) {
  TomlReader r(t, path);
  DropScene sc = default_drop_scene();
  sc.source = path;
  if (auto m = r.string_opt("material")) {
    const bool is_path = m->find('/') != std::string::npos || std::filesystem::path(*m).extension() == ".toml";
    sc.spec.material = load_material(is_path && std::filesystem::path(*m).is_relative() ? (base / *m).string() : *m);
  }
  if (auto v = r.quantity_opt("size", Dimension::Length)) {
    if (!(*v > 0) || *v > 1.0) throw InputError(r.at("size") + ": must be in (0, 1 m]");
    sc.spec.size = *v;
  }
  if (auto v = r.string_opt("shape")) {
    const bool builtin = *v == "ore" || *v == "cube" || *v == "sphere";
    set_shape(sc, builtin || std::filesystem::path(*v).is_absolute() ? *v : (base / *v).string());
  }
  if (auto v = r.integer_opt("count")) {
    if (*v < 1 || *v > 100000) throw InputError(r.at("count") + ": must be in [1, 100000]");
    sc.spec.count = static_cast<int>(*v);
  }
  ImpactChoice c;
  c.energy = r.quantity_opt("energy", Dimension::SpecificEnergy);
  c.velocity = r.quantity_opt("velocity", Dimension::Velocity);
  c.height = r.quantity_opt("height", Dimension::Length);
  c.probability = r.number_opt("probability");
  if (auto v = r.integer_opt("seed")) {
    if (*v < 0) throw InputError(r.at("seed") + ": must be in [0, 2^63-1]");
    sc.spec.seed = static_cast<std::uint64_t>(*v);
  }
  if (auto v = r.boolean_opt("random_orientation")) sc.spec.random_orientation = *v;
  if (auto v = r.quantity_opt("d_min", Dimension::Length)) {
    if (!(*v > 0)) throw InputError(r.at("d_min") + ": must be positive");
    sc.spec.settings.d_min = *v;
  }
  if (auto v = r.quantity_opt("time_limit", Dimension::Time)) {
    if (!(*v > 0)) throw InputError(r.at("time_limit") + ": must be positive");
    sc.spec.time_limit = *v;
  }
  if (auto v = r.quantity_opt("after", Dimension::Time)) {
    if (!(*v > 0)) throw InputError(r.at("after") + ": must be positive (leave it out to follow until rest)");
    sc.spec.after = *v;
  }
  if (auto out = r.table_opt("output")) {
    if (auto d = out->string_opt("dir")) {
      if (d->empty()) throw InputError(out->at("dir") + ": empty path");
      sc.out_dir = *d;
    }
    if (auto d = out->string_opt("vtk")) {
      if (d->empty()) throw InputError(out->at("vtk") + ": empty path");
      sc.vtk_dir = *d;
    }
    if (auto v = out->quantity_opt("vtk_interval", Dimension::Time)) {
      if (!(*v > 0)) throw InputError(out->at("vtk_interval") + ": must be positive");
      sc.vtk_interval = *v;
    }
    out->reject_unknown();
  }
  if (auto cam = r.table_opt("camera")) {
    auto vec = [&](const char* key) -> std::optional<Vec3> {
      if (!cam->has(key)) return std::nullopt;
      const auto v = cam->number_array(key, 3);
      return Vec3(v[0], v[1], v[2]);
    };
    sc.camera_position = vec("position");
    sc.camera_target = vec("target");
    if (auto f = cam->number_opt("fov_deg")) {
      if (!(*f > 0 && *f < 180)) throw InputError(cam->at("fov_deg") + ": must be in (0, 180) degrees");
      sc.camera_fov = *f * M_PI / 180.0;
    }
    if (sc.camera_position.has_value() != sc.camera_target.has_value()) {
      throw InputError(cam->at("position") + ": give both position and target (unit: m)");
    }
    cam->reject_unknown();
  }
  if (auto st = r.table_opt("settings")) read_settings(*st, sc.spec.settings);
  r.reject_unknown();
  // The default energy belongs to the default material and size: re-resolve it if they changed.
  if (!c.energy && !c.velocity && !c.height && !c.probability) c.probability = 0.5;
  apply_impact(sc, c, path);
  validate_settings(sc.spec.settings, path);
  validate_run(sc.spec, path);
  if (sc.spec.settings.d_min >= sc.spec.size) throw InputError(path + ": d_min must be smaller than size");
  return sc;
}

}  // namespace

DropScene load_drop_scene(const std::string& path) {
  return read_drop_scene(parse_toml_file(path), path, std::filesystem::path(path).parent_path());
}

DropScene parse_drop_scene(const std::string& toml_text, const std::string& where, const std::string& base_dir) {
  if (toml_text.size() > kMaxTomlFileBytes) throw InputError(where + ": text too large");
  toml::table t;
  try {
    t = toml::parse(toml_text, where);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << where << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(msg.str());
  }
  return read_drop_scene(t, where, base_dir);
}

}  // namespace breaksim::scene
