#pragma once
/// \file Drop-test scenes: TOML files (quantities with units) or the built-in default, the
/// paper's copper ore at the energy of P0 = 50 %.
#include <optional>
#include <string>

#include "sim/drop.hpp"

namespace breaksim::scene {

/// A drop scene ready to run.
struct DropScene {
  sim::DropSpec spec;                 ///< SI units
  std::string shape_name = "ore";     ///< "ore", "cube", "sphere" or a mesh path
  double nominal_energy = 0.0;        ///< v^2/2 at impact (unit: J/kg)
  std::string out_dir = "results/drop";  ///< default output folder
  double vtk_interval = 0.0;          ///< VTK snapshot interval; 0 = none (unit: s)
  std::string source = "built-in default";  ///< where it came from, for reports
  std::string warning;                ///< e.g. a non-convex mesh replaced by its hull
  /// Camera for frames ([camera] table); unset: automatic framing.
  std::optional<Vec3> camera_position, camera_target;  ///< (unit: m)
  double camera_fov = 0.0;            ///< vertical field of view; 0 = the renderer's default (unit: rad)
};

/// The built-in default: copper ore, 5.47 mm, the generic ore shape, 48 drops at the energy of
/// P0 = 50 % (445.3 J/kg, 29.84 m/s), d_min 0.25 mm, seed 1.
DropScene default_drop_scene();

/// Loads a scene file; every key is optional and defaults to the built-in scene. Throws
/// InputError naming the file and key for malformed TOML, unknown keys, wrong units, a missing
/// or open mesh, or an energy outside the model's range (0, Emax).
DropScene load_drop_scene(const std::string& path);

/// How the impact is given; exactly one may be set. Resolves to the impact velocity, checking
/// the energy against the model's range. Throws InputError.
struct ImpactChoice {
  std::optional<double> energy;       ///< nominal specific energy v^2/2 (unit: J/kg)
  std::optional<double> velocity;     ///< (unit: m/s)
  std::optional<double> height;       ///< drop height from rest, no drag (unit: m)
  std::optional<double> probability;  ///< the model energy of this breakage probability in (0,1)
};
void apply_impact(DropScene& scene, const ImpactChoice& choice, const std::string& where);

/// Checks every simulation setting's range; throws InputError naming "settings.<key>".
void validate_settings(const sim::SimSettings& s, const std::string& where);

/// "effective_mass" or "centroid" (sim::ContactEnergy); throws InputError naming `where`.
sim::ContactEnergy parse_contact_energy(const std::string& name, const std::string& where);
/// "approach" or "own_size"; anything else: InputError naming `where`.
sim::StepBound parse_step_bound(const std::string& name, const std::string& where);

/// Sets the particle shape by name or path (scaled to the scene's size by the simulation).
void set_shape(DropScene& scene, const std::string& name_or_path);

}  // namespace breaksim::scene
