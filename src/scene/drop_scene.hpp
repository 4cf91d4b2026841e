#pragma once
/// \file Drop-test scenes: TOML files (quantities with units) or the built-in default, the
/// paper's copper ore at the energy of P0 = 50 %.
#include <optional>
#include <string>

#include "sim/drop.hpp"

namespace breaksim::scene {

/// A drop scene ready to run.
struct DropScene {
  sim::DropSpec spec;                       ///< SI units
  std::string shape_name = "ore";           ///< "ore", "cube", "sphere" or a mesh path
  double nominal_energy = 0.0;              ///< v^2/2 at impact (unit: J/kg)
  std::string out_dir = "results/drop";     ///< default output folder
  double vtk_interval = 0.0;                ///< VTK snapshot interval; 0 = not given (unit: s)
  std::string vtk_dir;                      ///< VTK output folder ([output] vtk); empty = none
  std::string source = "built-in default";  ///< where it came from, for reports
  std::string warning;                      ///< e.g. a non-convex mesh replaced by its hull
  /// Camera for frames ([camera] table); unset: automatic framing.
  std::optional<Vec3> camera_position, camera_target;  ///< (unit: m)
  double camera_fov = 0.0;                             ///< vertical field of view; 0 = the renderer's default (unit: rad)
};

/// The built-in default: copper ore, 5.47 mm, the generic ore shape, 48 drops at the energy of
/// P0 = 50 % (445.3 J/kg, 29.84 m/s), d_min 0.25 mm, seed 1.
DropScene default_drop_scene();

/// Loads a scene file; every key is optional and defaults to the built-in scene. Throws
/// InputError naming the file and key for malformed TOML, unknown keys, wrong units, a missing
/// or open mesh, or an energy outside the model's range (0, Emax).
DropScene load_drop_scene(const std::string& path);
/// The same from TOML text (e.g. built by the Python API from a dict): `where` names the source
/// in messages; relative mesh and material paths start from `base_dir` (empty: the current folder).
DropScene parse_drop_scene(const std::string& toml_text, const std::string& where, const std::string& base_dir);

/// How the impact is given; exactly one may be set. Resolves to the impact velocity, checking
/// the energy against the model's range. Throws InputError.
struct ImpactChoice {
  std::optional<double> energy;       ///< nominal specific energy v^2/2 (unit: J/kg)
  std::optional<double> velocity;     ///< (unit: m/s)
  std::optional<double> height;       ///< drop height from rest, no drag (unit: m)
  std::optional<double> probability;  ///< the model energy of this breakage probability in (0,1)
};
void apply_impact(DropScene& scene, const ImpactChoice& choice, const std::string& where);

/// Checks the run's own fields (count, seed, time limit, after, size); throws InputError.
void validate_run(const sim::DropSpec& spec, const std::string& where);

/// Upper estimate of the simulation steps of a run: count x the simulated horizon (time_limit,
/// or `after` when set) over the step the impact speed allows (max_motion_fraction x size / v,
/// at most max_time_step).
double estimated_steps(const sim::DropSpec& spec);

/// Largest estimated_steps() run without `allow` (about half an hour on one core at the
/// measured ~10^4 steps/s of the default scene).
inline constexpr double kMaxEstimatedSteps = 2e7;

/// Throws InputError, naming the estimate, the bound and `flag`, if estimated_steps(spec) >
/// kMaxEstimatedSteps and `allow` is false.
void check_run_length(const sim::DropSpec& spec, bool allow, const std::string& flag);

/// "effective_mass" or "centroid" (sim::ContactEnergy); throws InputError naming `where`.
sim::ContactEnergy parse_contact_energy(const std::string& name, const std::string& where);
/// "approach" or "own_size"; anything else: InputError naming `where`.
sim::StepBound parse_step_bound(const std::string& name, const std::string& where);

/// Sets the particle shape by name or path (scaled to the scene's size by the simulation).
void set_shape(DropScene& scene, const std::string& name_or_path);

}  // namespace breaksim::scene
