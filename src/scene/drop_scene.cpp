#include "scene/drop_scene.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <variant>

#include "core/error.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"
#include "scene/internal/fragmenter_settings.hpp"
#include "scene/internal/toml_reader.hpp"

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
      msg << where << ": impact energy " << E << " J/kg is outside the model's range (0, " << Emax << ") J/kg for " << m.name
          << " at " << L * 1e3 << " mm";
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
  if (auto e = enum_from_name(sim::kContactEnergyNames, v)) return *e;
  throw InputError(where + ": expected " + enum_choices(sim::kContactEnergyNames));
}

sim::StepBound parse_step_bound(const std::string& v, const std::string& where) {
  if (auto e = enum_from_name(sim::kStepBoundNames, v)) return *e;
  throw InputError(where + ": expected " + enum_choices(sim::kStepBoundNames));
}

namespace {

// Every field of sim::setting_fields() read from [settings]; ranges are checked afterwards by
// validate_settings (integers here already, so that they fit).
void read_settings(TomlReader& r, sim::SimSettings& s) {
  for (const sim::SettingField& f : sim::setting_fields()) {
    if (!f.in_settings_table) continue;
    const std::string key = f.name;
    if (const auto* m = std::get_if<double sim::SimSettings::*>(&f.member)) {
      const std::optional<double> v =
          f.dimension == Dimension::Dimensionless ? r.number_opt(key) : r.quantity_opt(key, f.dimension);
      if (v) s.** m = *v;
    } else if (const auto* im = std::get_if<int sim::SimSettings::*>(&f.member)) {
      if (auto v = r.integer_opt(key)) {
        const long long lo = f.zero_allowed ? 0 : static_cast<long long>(f.lo), hi = static_cast<long long>(f.hi);
        if (*v < lo || *v > hi) {
          throw InputError(r.at(key) + ": must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        }
        s.** im = static_cast<int>(*v);
      }
    } else if (const auto* bm = std::get_if<bool sim::SimSettings::*>(&f.member)) {
      if (auto v = r.boolean_opt(key)) s.** bm = *v;
    } else if (const auto* c = std::get_if<sim::SettingChoice>(&f.member)) {
      if (auto v = r.string_opt(key)) {
        if (!c->set(s, *v)) throw InputError(r.at(key) + ": expected " + c->choices());
      }
    }
  }
  r.reject_unknown();
}

}  // namespace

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
    << " drops, time limit " << spec.time_limit << " s, after " << spec.after << " s), above the bound of " << kMaxEstimatedSteps
    << " (about half an hour); shorten time_limit or after, lower count, or add " << flag;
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
  // The fragmenter's settings; its d_min and impact_refinement are the simulation's (one source).
  if (auto fr = r.table_opt("fragmenter")) {
    read_fragmenter_settings(
        *fr, sc.spec.settings.fragmenter,
        {{"d_min", "set by the scene's d_min (top level), which the simulation passes to the fragmenter"},
         {"impact_refinement", "set by settings.impact_refinement, which the simulation passes to the fragmenter"}});
  }
  r.reject_unknown();
  // The default energy belongs to the default material and size: re-resolve it if they changed.
  if (!c.energy && !c.velocity && !c.height && !c.probability) c.probability = 0.5;
  apply_impact(sc, c, path);
  sim::validate_settings(sc.spec.settings, path);
  validate_run(sc.spec, path);
  if (sc.spec.settings.d_min >= sc.spec.size) throw InputError(path + ": d_min must be smaller than size");
  return sc;
}

}  // namespace

DropScene load_drop_scene(const std::string& path) {
  return read_drop_scene(parse_toml_file(path), path, std::filesystem::path(path).parent_path());
}

DropScene parse_drop_scene(const std::string& toml_text, const std::string& where, const std::string& base_dir) {
  return read_drop_scene(parse_toml_text(toml_text, where), where, base_dir);
}

}  // namespace breaksim::scene
