#pragma once
/// \file What the renderer draws: the state of the scene at one instant, in SI units.
/// Filled by the simulation (or a synthetic scene); knows nothing of the physics engine.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/geometry.hpp"

namespace breaksim::render {

/// One rigid body (a particle or a fragment) at one instant.
struct BodyState {
  /// Convex shape in the body's local frame (unit: m); faces CCW seen from outside.
  ConvexPolyhedron shape;
  /// Orientation: world = rotation * local + translation (dimensionless, orthonormal).
  Mat3 rotation = Mat3::Identity();
  /// Position of the local origin in the world (unit: m).
  Vec3 translation = Vec3::Zero();
  /// Identifier of this body, unique within the snapshot.
  std::int64_t id = 0;
  /// Identifier of the body this one broke from; -1 for an original (unbroken) particle.
  /// "Colour by parent" colours a body by parent_id, or by its own id when parent_id is -1.
  std::int64_t parent_id = -1;
  /// Breakage generation: 0 for an original particle, parent's generation + 1 for a fragment.
  int generation = 0;
  /// Sieve size, as core::sieve_size (unit: m).
  double sieve_size = 0.0;
  /// Specific energy absorbed so far, e.g. the damage-accumulation input (unit: J/kg).
  double absorbed_energy = 0.0;
};

/// The anvil (target plate): a box.
struct AnvilState {
  Vec3 half_extents = Vec3(0.05, 0.05, 0.01);  ///< half sizes along its local axes (unit: m), all > 0
  Mat3 rotation = Mat3::Identity();            ///< world = rotation * local + translation
  Vec3 translation = Vec3::Zero();             ///< centre of the box in the world (unit: m)
};

/// The scene at one instant.
struct Snapshot {
  double time = 0.0;                ///< simulated time (unit: s)
  std::vector<BodyState> bodies;    ///< particles and fragments
  std::optional<AnvilState> anvil;  ///< absent: no anvil drawn
  Vec3 up = Vec3::UnitZ();          ///< world "up" (opposite to gravity), for the automatic camera; non-zero
  std::int64_t fines_count = 0;     ///< number of cells that left the simulation as fines
  double fines_mass = 0.0;          ///< their total mass (unit: kg)
};

}  // namespace breaksim::render
