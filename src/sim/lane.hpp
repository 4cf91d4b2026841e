#pragma once
/// \file One Bullet world ("lane"): an anvil and particles, contact events, damage, breakage.
/// Bullet types stay in lane.cpp. SI units at this interface.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "model/material.hpp"
#include "sim/settings.hpp"

namespace breaksim::sim {

/// A particle placed in a lane (SI units).
struct InitialBody {
  ConvexPolyhedron shape;                ///< in the world frame at t = 0 (unit: m)
  Vec3 velocity = Vec3::Zero();          ///< of the centroid (unit: m/s)
  Vec3 angular_velocity = Vec3::Zero();  ///< (unit: rad/s)
  double size = 0.0;                     ///< size class L for the model (unit: m); 0 = its sieve size
  /// Fracture energy (unit: J/kg); < 0 = sample from P0 at `size` with the lane's generator.
  double fracture_energy = -1.0;
};

/// A body as reported (SI units).
struct BodyView {
  int id = 0;                             ///< unique within the lane; original particles are 0..n-1
  int parent = -1;                        ///< id of the body it broke from, -1 for an original particle
  int origin = 0;                         ///< id of the original particle it descends from
  int generation = 0;                     ///< 0 for an original particle, parent's + 1 for fragments
  double size = 0.0;                      ///< sieve size (unit: m)
  double mass = 0.0;                      ///< (unit: kg)
  double absorbed_specific_energy = 0.0;  ///< sum over its events (unit: J/kg)
  double fracture_energy = 0.0;           ///< current threshold E_n (unit: J/kg)
  double initial_fracture_energy = 0.0;   ///< E_0 (unit: J/kg)
  bool asleep = false;
  bool ballistic = false;                ///< separated from everything: flies on in closed form, outside Bullet
  Vec3 position = Vec3::Zero();          ///< centroid (unit: m)
  Mat3 rotation = Mat3::Identity();      ///< body frame -> world
  Vec3 velocity = Vec3::Zero();          ///< (unit: m/s)
  Vec3 angular_velocity = Vec3::Zero();  ///< (unit: rad/s)
  ConvexPolyhedron local_shape;          ///< exact cell in the body frame (unit: m)
};

/// One stressing event: one loading of a contact between two bodies (b = -1: the anvil).
struct ContactEvent {
  double time = 0.0;  ///< (unit: s)
  int body_a = 0, body_b = -1;
  double approach_speed = 0.0;                         ///< pre-impact normal approach speed at the contact (unit: m/s)
  double energy = 0.0;                                 ///< 1/2 m_eff v_n^2 (unit: J)
  double specific_energy_a = 0.0;                      ///< share of a / mass of a (unit: J/kg)
  double specific_energy_b = 0.0;                      ///< share of b / mass of b (unit: J/kg); 0 for the anvil
  double damage_before_a = 0.0, damage_after_a = 0.0;  ///< 1 - E_n/E_0 (dimensionless)
  double damage_before_b = 0.0, damage_after_b = 0.0;
  bool broke_a = false, broke_b = false;
  double t10_a = 0.0, t10_b = 0.0;  ///< model t10 of a breakage (mass %)
};

/// Progeny of a breakage that left the world as fines (below d_min).
struct FinesRecord {
  int origin = 0;                     ///< original particle
  std::vector<double> sizes, masses;  ///< (unit: m, kg)
};

/// Timing of a lane's work (wall clock, not part of any result hash) (unit: s).
struct LaneTiming {
  double bullet = 0.0, breakage = 0.0, fragmenter = 0.0;
  /// Parts of `bullet`: collision detection (broadphase + narrowphase) and the constraint solver.
  double collision = 0.0, solver = 0.0;
  /// Narrowphase calls made and skipped by the separation bound (unit: count). Since the
  /// seventh pass the fast path decides before Bullet's needsCollision, so pairs of two
  /// sleeping bodies that it skips are counted as skipped too.
  std::uint64_t pairs_processed = 0, pairs_skipped = 0;
  /// GJK distance queries made to refresh the separation bounds (unit: count).
  std::uint64_t pairs_probed = 0;
  /// GJK queries made by the step bound for the separating axis of a pair that could set the step (unit: count).
  std::uint64_t step_bound_probes = 0;
  /// With Lane::set_verify_skips: skipped narrowphase calls checked by GJK, and those whose
  /// hulls GJK found touching or overlapping (0 if every skip was sound) (unit: count).
  std::uint64_t skips_verified = 0, skip_violations = 0;
};

/// The anvil of a lane: a box whose top face is the plane z = 0.
struct AnvilDefinition {
  bool present = true;      ///< false: a lane without anvil (free flight, body-body contacts)
  double half_size = 0.05;  ///< half the side of its top face (unit: m), > 0
  double mass = 0.0;        ///< 0 = fixed; > 0 = free to move (unit: kg)
  /// No anvil.
  static AnvilDefinition none() {
    AnvilDefinition a;
    a.present = false;
    return a;
  }
  /// An anvil of this half size (unit: m) and mass (unit: kg; 0 = fixed).
  static AnvilDefinition box(double half_size_m, double mass_kg = 0.0) {
    AnvilDefinition a;
    a.half_size = half_size_m;
    a.mass = mass_kg;
    return a;
  }
};

/// One Bullet world. Not thread-safe; one lane per thread.
class Lane {
public:
  /// `seed` drives every random choice in the lane (fracture energies, fragment seeds). Throws
  /// InputError naming the setting if `settings` is out of range (sim::validate_settings) or the
  /// anvil definition is invalid.
  Lane(const model::Material& material, const SimSettings& settings, std::uint64_t seed, const AnvilDefinition& anvil = {});
  ~Lane();
  Lane(const Lane&) = delete;
  Lane& operator=(const Lane&) = delete;

  /// Adds a particle; returns its id. Throws InputError for a non-convex shape.
  int add(const InitialBody& body);

  /// The initial fracture energy E_0 (unit: J/kg) that add() samples for the first particle of
  /// a lane made with `material` and `seed` when the particle brings none, for a size class
  /// `size_class` (unit: m): known before the lane runs (run_drops schedules by it).
  static double first_fracture_energy(const model::Material& material, std::uint64_t seed, double size_class);

  /// Moves a body's centroid (back into the world if it was flying ballistically) to `position` (unit: m) with `velocity` (unit:
  /// m/s) and no spin, keeping its orientation or restoring the one it was created with: scripted repeated loadings (tests,
  /// studies).
  void relaunch(int id, const Vec3& position, const Vec3& velocity, bool initial_orientation = false);

  /// Advances one adaptive step (at most `max_dt`, unit: s); returns the step taken (unit: s).
  /// Throws std::runtime_error if a state becomes NaN or the step falls below min_time_step.
  double step(double max_dt);

  double time() const;  ///< simulated time (unit: s)
  std::uint64_t steps() const;
  std::vector<BodyView> bodies() const;
  /// Number of bodies (in the world, asleep, ballistic or collected) without copying them (unit: count).
  int body_count() const;
  /// Collect the progeny as spawned: fragments of a breakage are recorded (cell, mass, size,
  /// velocity field) but not built as Bullet bodies; they fly on in closed form and take part
  /// in no further contact. For runs that end at the first breakage (validation). Default off.
  void set_collect_progeny(bool collect);
  /// Test aid: every narrowphase call the separation bound skips is checked by GJK (the hulls
  /// must be apart); counted in timing().skips_verified and skip_violations. Slow. Default off.
  void set_verify_skips(bool verify);
  const std::vector<ContactEvent>& events() const;
  const std::vector<FinesRecord>& fines() const;
  double fines_mass() const;    ///< (unit: kg)
  double body_mass() const;     ///< (unit: kg)
  double initial_mass() const;  ///< (unit: kg)
  /// Largest |bodies + fines - initial| / initial seen after any step (dimensionless).
  double max_mass_error() const;
  /// Mechanical energy of bodies: kinetic + gravitational potential (z = 0 at the anvil top) (unit: J).
  double mechanical_energy() const;
  /// Kinetic energy of the bodies, translation and rotation (unit: J).
  double kinetic_energy() const;
  /// Sum of the positive step-to-step increases of (mechanical energy + energy carried off by
  /// fines): energy the integration created (unit: J).
  double energy_created() const;
  /// Kinetic energy of the fragments just after each replacement minus the parent's just
  /// before, summed when positive (unit: J): 0 up to round-off.
  double replacement_energy_created() const;
  /// Number of bodies touching anything (unit: count).
  int bodies_in_contact() const;
  bool all_asleep() const;
  /// True when no further event can reach min_specific_energy: every body is asleep, flying
  /// away from the anvil without contacts, or too slow (speed + spin + fall from its height)
  /// to load any contact above the threshold. The breakage state can no longer change.
  bool quiescent() const;
  int broken_count() const;
  const LaneTiming& timing() const;
  /// Hash of the exact state (poses, velocities, ledger, events).
  std::uint64_t state_hash() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breaksim::sim
