#pragma once
/// \file One parent to fragment, from a material, a size, an energy or a t10 and a shape: the
/// checks and the set-up shared by `breaksim fragment` and the Python API.
#include <cstdint>
#include <optional>
#include <string>

#include "core/geometry.hpp"
#include "fragmenter/fragmenter.hpp"
#include "model/material.hpp"

namespace breaksim::scene {

/// What a user asks for (SI units). Messages name the CLI's options (`--energy`, ...).
struct FragmentJob {
  std::string material = "copper_ore";  ///< preset name or material .toml path
  double size = 5.47e-3;                ///< parent sieve size L (unit: m), > 0
  std::optional<double> energy;         ///< specific impact energy (unit: J/kg), in (0, Emax): t10 by eq. 6
  std::optional<double> t10;            ///< target t10 (mass %), in (0, 100); exactly one of energy, t10
  std::string mesh = "ore";             ///< ore, cube, sphere or a mesh path (OBJ/STL/PLY)
  double d_min = 0.25e-3;               ///< minimum fragment size (unit: m), in (0, L)
  std::optional<Vec3> impact;           ///< impact point in the parent's frame (unit: m)
  std::uint64_t seed = 1;               ///< the fragmenter's only source of randomness
  /// The fragmenter's settings (e.g. from load_fragmenter_settings); their d_min is replaced by
  /// the job's `d_min`.
  fragmenter::FragmenterSettings settings;
};

/// A checked job, ready for fragmenter::fragment(request, settings).
struct PreparedFragment {
  model::Material material;
  double size = 0.0;                        ///< (unit: m)
  double t10 = 0.0;                         ///< target t10 (mass %)
  fragmenter::FragmentRequest request;      ///< parent scaled to `size`, the model's progeny target
  fragmenter::FragmenterSettings settings;  ///< the job's settings with the job's d_min
  std::string warning;                      ///< e.g. a non-convex mesh replaced by its hull
};

/// Loads the material and the shape and checks every field; throws InputError naming the option.
PreparedFragment prepare_fragment(const FragmentJob& job);

/// The fragmenter's settings from a TOML file holding one [fragmenter] table (any field of
/// fragmenter::fragmenter_fields() but d_min, which the `fragment` command takes from --d-min;
/// others keep their defaults). Throws InputError naming the file and the key for a missing
/// table, an unknown key or a value out of its range.
fragmenter::FragmenterSettings load_fragmenter_settings(const std::string& path);
/// The same from TOML text (`where` names it in messages): the Python API's `settings` dict.
fragmenter::FragmenterSettings parse_fragmenter_settings(const std::string& toml_text, const std::string& where);

}  // namespace breaksim::scene
