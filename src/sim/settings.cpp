#include "sim/settings.hpp"

#include <cmath>

#include "core/error.hpp"

namespace breaksim::sim {
namespace {

// The accessors of an enum field, through its name table.
template <auto Member, const auto& Table>
SettingChoice choice_of() {
  return {[](const SimSettings& s) { return enum_name(Table, s.*Member); },
          [](SimSettings& s, const std::string& n) {
            const auto v = enum_from_name(Table, n);
            if (v) s.*Member = *v;
            return v.has_value();
          },
          [] { return enum_choices(Table); }};
}

std::vector<SettingField> make_fields() {
  using D = Dimension;
  constexpr double inf = 1e308;
  std::vector<SettingField> f;
  auto real = [&](const char* name, const char* json, double SimSettings::*m, D d, const char* unit, double lo, bool lo_open,
                  double hi, bool hi_open, const char* range, const char* doc) {
    SettingField x{name, json, m};
    x.dimension = d;
    x.unit = unit;
    x.lo = lo;
    x.hi = hi;
    x.lo_open = lo_open;
    x.hi_open = hi_open;
    x.range = range;
    x.doc = doc;
    f.push_back(x);
  };
  auto integer = [&](const char* name, int SimSettings::*m, double lo, double hi, bool zero, const char* range, const char* doc) {
    SettingField x{name, name, m};
    x.lo = lo;
    x.hi = hi;
    x.zero_allowed = zero;
    x.range = range;
    x.doc = doc;
    f.push_back(x);
  };
  auto flag = [&](const char* name, bool SimSettings::*m, const char* doc) {
    SettingField x{name, name, m};
    x.doc = doc;
    f.push_back(x);
  };
  auto choice = [&](const char* name, SettingChoice c, const char* doc) {
    SettingField x{name, name, c};
    x.doc = doc;
    f.push_back(x);
  };
  real("max_time_step", "max_time_step_s", &SimSettings::max_time_step, D::Time, "s", 0, true, 1e-3, false,
       "must be in (0, 1 ms]", "largest time step");
  real("max_free_time_step", "max_free_time_step_s", &SimSettings::max_free_time_step, D::Time, "s", 0, true, 1e-3, false,
       "must be in (0, 1 ms] (at most max_time_step: no free steps)", "largest time step while no pair can meet within it");
  real("min_time_step", "min_time_step_s", &SimSettings::min_time_step, D::Time, "s", 1e-13, false, inf, false,
       "must be in [1e-13 s, max_time_step]: a smaller step never ends a run",
       "smallest time step; a step needing less ends the run with an error");
  real("max_motion_fraction", "max_motion_fraction", &SimSettings::max_motion_fraction, D::Dimensionless, "", 0, true, 0.5, false,
       "must be in (0, 0.5]", "largest motion per step, fraction of a body's size");
  choice("step_bound", choice_of<&SimSettings::step_bound, kStepBoundNames>(), "what the step bound is measured against");
  flag("skip_separated_pairs", &SimSettings::skip_separated_pairs, "skip the narrowphase of pairs proven apart");
  flag("skip_band_pairs", &SimSettings::skip_band_pairs,
       "also skip pairs proven apart inside Bullet's contact breaking band (their points never reach the solver)");
  flag("body_frame_axes", &SimSettings::body_frame_axes,
       "keep a pair's separating axis in its first body's frame (fragments turning together keep their gap along it)");
  flag("refine_gaps", &SimSettings::refine_gaps,
       "bound the gap of a nearly touching pair along a separating axis (GJK) instead of its bounding spheres");
  flag("axis_closing_rate", &SimSettings::axis_closing_rate,
       "bound a step-setting pair's closing rate along its contact normal or separating axis too");
  flag("anvil_normal_approach", &SimSettings::anvil_normal_approach,
       "over the anvil's top face only the downward speed and spin close a body's gap");
  real("broadphase_prediction", "broadphase_prediction", &SimSettings::broadphase_prediction, D::Dimensionless, "", 0, false, 10,
       false, "must be in [0, 10]", "broadphase boxes reach ahead of a body's motion by this fraction of their half extent");
  flag("broadphase_swept_boxes", &SimSettings::broadphase_swept_boxes,
       "a moving body's broadphase box also covers its predicted pose after the step (Bullet's default)");
  integer("solver_iterations", &SimSettings::solver_iterations, 1, 10000, false, "must be in [1, 10000]",
          "constraint solver iterations per step");
  real("solver_tolerance", "solver_tolerance_m_per_s", &SimSettings::solver_tolerance, D::Velocity, "m/s", 0, false, 1.0, false,
       "must be in [0, 1] m/s", "the solver stops once no contact velocity changes by more");
  real("restitution", "restitution", &SimSettings::restitution, D::Dimensionless, "", 0, false, 1, false, "must be in [0, 1]",
       "coefficient of restitution");
  real("friction", "friction", &SimSettings::friction, D::Dimensionless, "", 0, false, 10, false, "must be in [0, 10]",
       "Coulomb friction coefficient");
  real("margin_fraction", "margin_fraction", &SimSettings::margin_fraction, D::Dimensionless, "", 0, true, 0.1, true,
       "must be in (0, 0.1)", "collision margin, fraction of a body's sieve size");
  real("restitution_velocity_threshold", "restitution_velocity_threshold_m_per_s", &SimSettings::restitution_velocity_threshold,
       D::Velocity, "m/s", 0, false, 10, false, "must be in [0, 10] m/s", "below this normal approach speed no restitution");
  integer("max_hull_vertices", &SimSettings::max_hull_vertices, 8, 100000, true, "must be 0 (no cap) or in [8, 100000]",
          "largest vertex count of a body's collision hull; 0 = no cap");
  integer("fragment_hull_vertices", &SimSettings::fragment_hull_vertices, 8, 100000, true,
          "must be 0 (no further cap) or in [8, 100000]",
          "largest vertex count of a fragment's collision hull; 0 = max_hull_vertices");
  real("rest_linear_speed", "rest_linear_speed_m_per_s", &SimSettings::rest_linear_speed, D::Velocity, "m/s", 0, false, inf,
       false, "must be >= 0", "sleeping: linear speed below this");
  // Read as a bare number: no angular-velocity unit suffixes.
  real("rest_angular_speed", "rest_angular_speed_rad_per_s", &SimSettings::rest_angular_speed, D::Dimensionless, "rad/s", 0,
       false, inf, false, "must be >= 0", "sleeping: and spin below this");
  real("rest_time", "rest_time_s", &SimSettings::rest_time, D::Time, "s", 0, false, inf, false, "must be >= 0",
       "sleeping: for this long");
  real("min_specific_energy", "min_specific_energy_J_per_kg", &SimSettings::min_specific_energy, D::SpecificEnergy, "J/kg", 0,
       false, inf, false, "must be >= 0", "contact events below this are ignored");
  choice("contact_energy", choice_of<&SimSettings::contact_energy, kContactEnergyNames>(), "energy measure of a contact event");
  choice("event_point", choice_of<&SimSettings::event_point, kEventPointNames>(),
         "point of a new loading: centre of the contact patch of the hulls, or impulse-weighted");
  real("d_min", "d_min_m", &SimSettings::d_min, D::Length, "m", 0, true, inf, false, "must be positive",
       "smallest fragment kept as a body; smaller progeny goes to the fines");
  f.back().in_settings_table = false;  // a scene key, beside the size it must stay below
  choice("e50b", choice_of<&SimSettings::e50b_reading, model::kE50bReadingNames>(), "reading of E50b (eq. 7)");
  choice("progeny", choice_of<&SimSettings::progeny_model, model::kProgenyModelNames>(), "progeny size distribution model");
  flag("inherit_damage", &SimSettings::inherit_damage, "fragments keep the parent's damage");
  choice("spawn_velocity", choice_of<&SimSettings::spawn_velocity, kSpawnVelocityNames>(), "velocity field given to fragments");
  real("impact_refinement", "impact_refinement", &SimSettings::impact_refinement, D::Dimensionless, "", 0, false, 100, false,
       "must be in [0, 100]", "refinement of fragment sizes toward the contact point");
  flag("rebreak", &SimSettings::rebreak, "fragments may break again");
  real("anvil_youngs_modulus", "anvil_youngs_modulus_Pa", &SimSettings::anvil_youngs_modulus, D::Pressure, "Pa", 0, false, inf,
       false, "must be >= 0 (0 = rigid)", "Young's modulus of the anvil; 0 = rigid");
  real("anvil_poisson_ratio", "anvil_poisson_ratio", &SimSettings::anvil_poisson_ratio, D::Dimensionless, "", -1, false, 0.5,
       true, "must be in [-1, 0.5)", "Poisson's ratio of the anvil");
  real("gravity", "gravity_m_per_s2", &SimSettings::gravity, D::Acceleration, "m/s^2", 0, false, 1e4, false,
       "must be in [0, 10^4] m/s^2", "gravity along -z");
  return f;
}

bool in_range(const SettingField& f, double v) {
  if (f.zero_allowed && v == 0) return true;
  const bool above = f.lo_open ? v > f.lo : v >= f.lo;
  const bool below = f.hi_open ? v < f.hi : v <= f.hi;
  return above && below;  // false for NaN
}

}  // namespace

const std::vector<SettingField>& setting_fields() {
  static const std::vector<SettingField> fields = make_fields();
  return fields;
}

const SettingField* find_setting(const std::string& name) {
  for (const SettingField& f : setting_fields())
    if (name == f.name) return &f;
  return nullptr;
}

SettingValue setting_value(const SimSettings& s, const SettingField& f) {
  struct Get {
    const SimSettings& s;
    SettingValue operator()(double SimSettings::*m) const { return s.*m; }
    SettingValue operator()(int SimSettings::*m) const { return s.*m; }
    SettingValue operator()(bool SimSettings::*m) const { return s.*m; }
    SettingValue operator()(const SettingChoice& c) const { return std::string(c.get(s)); }
  };
  return std::visit(Get{s}, f.member);
}

fragmenter::FragmenterSettings fragmenter_settings(const SimSettings& s) {
  fragmenter::FragmenterSettings f = s.fragmenter;
  f.d_min = s.d_min;
  f.impact_refinement = s.impact_refinement;
  return f;
}

void validate_settings(const SimSettings& s, const std::string& where) {
  auto bad = [&](const SettingField& f, const std::string& what) {
    throw InputError(where + ": settings." + f.name + ": " + what);
  };
  for (const SettingField& f : setting_fields()) {
    if (const auto* m = std::get_if<double SimSettings::*>(&f.member)) {
      if (!std::isfinite(s.**m)) bad(f, "must be finite");
      if (!in_range(f, s.**m)) bad(f, f.range);
    } else if (const auto* im = std::get_if<int SimSettings::*>(&f.member)) {
      if (!in_range(f, s.**im)) bad(f, f.range);
    }
  }
  if (s.min_time_step > s.max_time_step) bad(*find_setting("min_time_step"), find_setting("min_time_step")->range);
  fragmenter::validate_settings(fragmenter_settings(s), where, "fragmenter.");
}

}  // namespace breaksim::sim
