#pragma once
/// \file Settings of the simulation: every field has its unit (SI) and default. The field table
/// (setting_fields()) is the one place that names each field for the TOML reader, the validation
/// and the JSON output: a new setting is a member here plus a row there.
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/enum_names.hpp"
#include "core/units.hpp"
#include "fragmenter/settings.hpp"
#include "model/tavares.hpp"

namespace breaksim::sim {

/// What the fragments of a broken particle inherit.
enum class SpawnVelocity {
  /// The parent's rigid velocity field at the end of the loading phase of the breaking contact:
  /// the normal approach at the contact point is removed (the loading work, 1/2 m_eff v_n^2,
  /// is the energy of the breakage event). Default.
  PostLoading,
  /// The parent's rigid velocity field just before the event: fragments then hit the anvil
  /// themselves and may re-break (as in replacement schemes that spawn mid-flight).
  PreImpact,
};

/// How the specific energy of a contact event is measured.
enum class ContactEnergy {
  /// 1/2 m_eff v_n^2 at the contact point (model-notes.md): the work of the loading phase. A
  /// particle landing on a corner absorbs less than v^2/2. Default.
  EffectiveMass,
  /// 1/2 m_red (v_cm . n)^2 from the centroids' normal approach, m_red the pair's reduced mass:
  /// a drop absorbs v^2/2 whatever its orientation, as the nominal energy of a drop test assumes.
  CentroidApproach,
};

/// Where a new loading is applied (its point, for m_eff and the breakage).
enum class EventPoint {
  /// The centre of the contact patch from the two collision hulls: the vertices of each body
  /// that the approach reaches within the step (within v_n dt of its extreme along the
  /// normal), projected on the contact plane; the centroid of the overlap of their two
  /// polygons, or the mean of the vertices of one lying on the other's (a vertex or an edge
  /// on a face), else the impulse-weighted point. A face-on contact is centred whatever depth
  /// its first step lands at and whichever points Bullet's manifold holds then. Default.
  Patch,
  /// The impulse-weighted centre of the points the solver used in the first step (the rule
  /// before 2026-12-17): a face-on contact whose first step lands at a few tenths of a
  /// micrometre of penetration or less gets its impulse on part of the patch only and is
  /// measured off-centre, too low (docs/simulation.md, "Fourth pass").
  Impulse,
};

/// How the adaptive time step is bounded.
enum class StepBound {
  /// Conservative advancement (default): for every pair that can meet within the step (two
  /// bodies, or a body and the anvil), a bound on the speed at which their gap can close times
  /// the step stays below the gap (a lower bound: bounding spheres, cached GJK distances, the
  /// lowest hull vertex above the anvil) plus max_motion_fraction of the smaller body's size.
  /// Pairs that cannot meet do not limit the step; touching pairs limit their relative motion
  /// to max_motion_fraction of the smaller size per step.
  Approach,
  /// Every body moves at most max_motion_fraction of its own size per step, spin counted at
  /// its rim (the rule before issue 10).
  OwnSize,
};

inline constexpr std::array<EnumName<SpawnVelocity>, 2> kSpawnVelocityNames{
    {{SpawnVelocity::PostLoading, "post_loading"}, {SpawnVelocity::PreImpact, "pre_impact"}}};
inline constexpr std::array<EnumName<ContactEnergy>, 2> kContactEnergyNames{
    {{ContactEnergy::EffectiveMass, "effective_mass"}, {ContactEnergy::CentroidApproach, "centroid"}}};
inline constexpr std::array<EnumName<EventPoint>, 2> kEventPointNames{
    {{EventPoint::Patch, "patch"}, {EventPoint::Impulse, "impulse"}}};
inline constexpr std::array<EnumName<StepBound>, 2> kStepBoundNames{
    {{StepBound::Approach, "approach"}, {StepBound::OwnSize, "own_size"}}};

/// One settings struct for the Bullet world and the breakage layer.
struct SimSettings {
  // --- time stepping
  /// Largest time step while a pair of bodies (or a body and the anvil) can meet within it
  /// (unit: s). 2 us again since the fifth pass (2026-12-17): in the follow-up study (64 drops per
  /// material) the defaults are within every tolerance (normalised 0.81: 8.1 % less energy in the
  /// secondary events than the 0.2 us reference, tolerance 10 %) and on the Pareto front; 1 us is
  /// 0.58 at 1.3x the CPU, 5 us out of tolerance (12.7 %) (docs/simulation.md, "Fifth pass"). The
  /// contact patch's centre (event_point) keeps a face-on first contact exact at either cap.
  double max_time_step = 2e-6;
  /// Largest time step while no active body is in contact and no pair of bodies (nor a body
  /// and the anvil) can come within 2.5 x max_time_step of approach of touching in it: a lane in
  /// free flight or asleep (unit: s). A spinning body turns at most 2 x max_motion_fraction rad
  /// per such step; the step after a breakage is capped. At most max_time_step (for example
  /// equal to it) gives the rule before the fifth pass (every step capped, bit for bit).
  /// StepBound::OwnSize ignores it. Bodies flying between two contacts (fragments
  /// thrown up, a particle's flight after its rebound) no longer hold the lane at max_time_step;
  /// in the follow-up study it changes no measured physics (docs/simulation.md, "Fifth pass").
  double max_free_time_step = 50e-6;
  /// Smallest time step; a step needing less ends the run with an error (unit: s).
  double min_time_step = 1e-9;
  /// The step adapts so that no body moves more than this fraction of its own size in one
  /// step, spin counted at its rim (dimensionless).
  double max_motion_fraction = 0.01;
  /// What the step bound is measured against (see StepBound).
  StepBound step_bound = StepBound::Approach;
  /// With StepBound::Approach, a body over the rigid anvil's top face closes its gap to the
  /// anvil only by its downward speed (gravity's share in the step included) and its spin at
  /// its radius, not by its full speed: fragments sliding on the anvil no longer hold the step
  /// down. On by default since the follow-up study measured it against a reference that does not
  /// use it (docs/simulation.md).
  bool anvil_normal_approach = true;
  /// With StepBound::Approach, a pair of bodies close enough to set the step, and not touching,
  /// has its gap bounded along a separating axis (its last one, then GJK's) instead of by its
  /// bounding spheres: sibling fragments sliding apart stop holding the step down long before
  /// their spheres part. Off: the sphere and cached separation bounds only.
  bool refine_gaps = true;
  /// With StepBound::Approach, a pair that would set the step also has its closing rate bounded
  /// along one axis: its contact normal (touching at the last step) or its last separating axis.
  /// Along a fixed unit axis n the gap of the two hulls' projections closes at most at
  /// (v_A - v_B).n + |n x w_A| r_A + |n x w_B| r_B (plus second-order terms for the turn's chord
  /// and the spin's precession), where the full bound counts |v_A - v_B| and every spin whole;
  /// the overlap along n bounds the penetration, and may grow by the allowance past the pair's
  /// last depth. The pair may take the larger of the two steps. Off: the full bound only.
  bool axis_closing_rate = true;
  /// Pairs whose cached lower bound on their hull distance (GJK distance at a reference pose
  /// minus the relative motion since) exceeds Bullet's contact breaking threshold skip the
  /// narrowphase: it could add no contact point (results identical, measured).
  bool skip_separated_pairs = true;
  /// With skip_separated_pairs, also skip the narrowphase of a pair inside Bullet's contact
  /// breaking band: none of its manifold's points reached the solver and a lower bound on its
  /// hull distance (the cached bound, its bounding spheres, its projections on a separating
  /// axis, GJK) is positive. Bullet would add only points at a positive distance, which the
  /// solver ignores (contact processing threshold 0): the solved contacts are the same, but the
  /// manifolds keep such points unrefreshed and are created later, so the solver's order and
  /// the state's rounding differ (off: the results of skip_separated_pairs alone, bit for bit).
  bool skip_band_pairs = true;
  /// A pair's last separating axis (refine_gaps, skip_band_pairs) is kept in the frame of its
  /// body with the smaller id, so fragments turning together (a broken body's spin) keep their
  /// gap along it; off: in the world frame, where their turning uses it up within a few steps
  /// and GJK is asked again (the sixth pass's rule, bit for bit).
  bool body_frame_axes = true;
  /// Bullet's dynamic-tree broadphase (btDbvtBroadphase::m_prediction, dimensionless): a
  /// moving body's box in the tree reaches ahead of its motion, along each axis it moves on, by
  /// this fraction of its half extent (on top of Bullet's fixed 0.05 mm margin), so the tree
  /// re-inserts it and re-collides it with the tree less often; the tree then holds somewhat
  /// more pairs whose boxes overlap. 0 is Bullet's default. For a given state Bullet finds the
  /// same pairs and contacts, in another order, so the solver's order and the state's rounding
  /// differ.
  double broadphase_prediction = 0.25;
  /// Bullet's swept broadphase boxes: a moving body's box also covers the pose its velocity
  /// would reach within the step before the solver acts (Bullet's default). Off (the default
  /// since 2026-12-21): the box covers the body at its current pose, widened by Bullet's
  /// contact breaking threshold on each side as Bullet's is, and a sleeping body's box is not
  /// recomputed while it sleeps. The narrowphase adds points only within that threshold at the
  /// current poses, so no pair that could hold a point is left out; how far a body moves in a
  /// step is the step bound's business (its own sweep over the bodies, not the broadphase's
  /// pairs), and Bullet's continuous collision detection, which integrates its own prediction,
  /// stays on. Bullet no longer integrates every body's predicted pose before each step. The
  /// pairs whose boxes overlapped only through the swept part are not visited, so for a given
  /// state the other pairs come in another order and the state's rounding differs.
  bool broadphase_swept_boxes = false;
  /// Solver iterations per step (dimensionless). Fewer than about 100 leave a face-on
  /// impact of a cube asymmetric (spurious spin: 50 rad/s at 10 iterations).
  int solver_iterations = 100;
  /// The solver stops iterating once no contact's velocity changes by more than this in an
  /// iteration (unit: m/s).
  double solver_tolerance = 1e-4;
  // --- contact
  /// Coefficient of restitution for normal impacts, particle-anvil and particle-particle
  /// (dimensionless, in [0, 1]).
  double restitution = 0.5;
  /// Coulomb friction coefficient (dimensionless).
  double friction = 0.5;
  /// Collision margin as a fraction of each body's sieve size (dimensionless).
  double margin_fraction = 0.005;
  /// Below this normal approach speed restitution is not applied (unit: m/s).
  double restitution_velocity_threshold = 1e-3;
  /// Maximum vertices of a fragment's collision hull; mass properties always come from the
  /// exact cell; 0 = no cap (dimensionless).
  int max_hull_vertices = 48;
  /// Maximum vertices of a fragment's collision hull (the smaller of this and max_hull_vertices
  /// applies to fragments; the original particles keep max_hull_vertices); 0 = no further cap
  /// (dimensionless). 24 was measured as accurate as 48 in the follow-up study, 16 was not
  /// (docs/simulation.md).
  int fragment_hull_vertices = 24;
  // --- rest and sleeping
  /// A body slower than this (linear, unit: m/s) ...
  double rest_linear_speed = 2e-3;
  /// ... and turning slower than this (unit: rad/s) ...
  double rest_angular_speed = 2.0;
  /// ... for this long is put to sleep (unit: s).
  double rest_time = 5e-5;
  // --- breakage layer
  /// Energy measure of a contact event.
  ContactEnergy contact_energy = ContactEnergy::EffectiveMass;
  /// Point and normal of a new loading.
  EventPoint event_point = EventPoint::Patch;
  /// Contact events whose specific energy is below this are ignored (no damage, no log entry)
  /// (unit: J/kg). In mills this cut-off changes results: many weak events add damage.
  double min_specific_energy = 1.0;
  /// Minimum fragment size kept as a body; smaller progeny goes to the fines ledger (unit: m).
  double d_min = 0.25e-3;
  /// E50b reading for t10 (eq. 7).
  model::E50bReading e50b_reading = model::E50bReading::Exact;
  /// Progeny size distribution model.
  model::ProgenyModel progeny_model = model::ProgenyModel::IncompleteBeta;
  /// Fragments keep the parent's accumulated damage (their fracture energy is scaled by
  /// E_n/E_0 of the parent) instead of starting undamaged.
  bool inherit_damage = false;
  /// Velocity field given to fragments.
  SpawnVelocity spawn_velocity = SpawnVelocity::PostLoading;
  /// Refinement of fragment sizes toward the contact point (passed to the fragmenter).
  double impact_refinement = 1.0;
  /// The fragmenter's settings for every breakage (a scene's [fragmenter] table). Its d_min and
  /// impact_refinement are not used: the simulation's own d_min and impact_refinement above are
  /// the single source of those two (see fragmenter_settings()); scenes refuse them in [fragmenter].
  fragmenter::FragmenterSettings fragmenter;
  /// Fragments may break again on later contacts.
  bool rebreak = true;
  // --- anvil
  /// Young's modulus of the anvil; 0 = rigid (unit: Pa).
  double anvil_youngs_modulus = 0.0;
  /// Poisson's ratio of the anvil (dimensionless).
  double anvil_poisson_ratio = 0.3;
  /// Gravity along -z (unit: m/s^2).
  double gravity = 9.81;
};

/// An enum-valued field: its value by name and back (through the enum's name table).
struct SettingChoice {
  const char* (*get)(const SimSettings&);
  /// Sets the field from `name`; false if no enumerator has that name.
  bool (*set)(SimSettings&, const std::string& name);
  std::string (*choices)();  ///< "a" or "b", for messages
};

/// One field of SimSettings: name, member, unit, range, doc.
struct SettingField {
  const char* name;      ///< key under [settings] in a scene file and in messages
  const char* json_key;  ///< key in the outputs' "settings" (SI unit in the name where dimensional)
  std::variant<double SimSettings::*, int SimSettings::*, bool SimSettings::*, SettingChoice> member;
  /// Numbers: read with this unit (a string with a suffix, or a bare number in SI); Dimensionless
  /// fields are read as bare numbers only.
  Dimension dimension = Dimension::Dimensionless;
  const char* unit = "";  ///< SI unit as documented ("" = dimensionless)
  /// Range of numbers: lo/hi (inclusive unless open); every real must also be finite.
  double lo = -1e308, hi = 1e308;
  bool lo_open = false, hi_open = false;
  bool zero_allowed = false;      ///< 0 is accepted outside [lo, hi] (e.g. "no cap")
  const char* range = "";         ///< the range as a message gives it ("must be ...")
  bool in_settings_table = true;  ///< read from [settings] (d_min is a scene key)
  const char* doc = "";
};

/// Every field of SimSettings, in output order.
const std::vector<SettingField>& setting_fields();

/// The field called `name`, or nullptr.
const SettingField* find_setting(const std::string& name);

/// A field's value for output: a number, an integer, a flag or an enum's name.
using SettingValue = std::variant<double, int, bool, std::string>;
SettingValue setting_value(const SimSettings& s, const SettingField& f);

/// The settings the simulation passes to the fragmenter: s.fragmenter with d_min and
/// impact_refinement replaced by the simulation's own (s.d_min, s.impact_refinement).
fragmenter::FragmenterSettings fragmenter_settings(const SimSettings& s);

/// Checks every field's range (and min_time_step <= max_time_step); throws InputError
/// "<where>: settings.<name>: must be ...", then the fragmenter's settings as passed
/// (fragmenter_settings(s)): "<where>: fragmenter.<name>: must be ...". Called by sim at its
/// entry (run_drop, Lane) and by the scene reader, which names the file.
void validate_settings(const SimSettings& s, const std::string& where);

}  // namespace breaksim::sim
