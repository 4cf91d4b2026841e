#pragma once
/// \file Drop tests: N particles, each in its own lane (Bullet world), dropped on the anvil.
/// Lanes run in parallel, one world per thread; results do not depend on the thread count.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "model/material.hpp"
#include "sim/lane.hpp"
#include "sim/settings.hpp"

namespace breaksim::sim {

/// A drop test, SI units. The flight is ballistic and computed in closed form: each particle
/// starts `start_gap` above the anvil with the velocity that makes its impact speed exactly
/// `impact_velocity`.
struct DropSpec {
  model::Material material;
  ConvexPolyhedron shape;          ///< particle shape, any size (scaled to `size`) (unit: m)
  double size = 5.47e-3;           ///< sieve size of each particle = model size class L (unit: m)
  int count = 48;                  ///< number of drops (the paper's grid: 48)
  double impact_velocity = 0.0;    ///< normal impact speed (unit: m/s), > 0
  std::uint64_t seed = 1;          ///< drives orientations, fracture energies and fragments
  bool random_orientation = true;  ///< uniformly random orientation per particle
  double start_gap = 0.01;         ///< gap between the lowest vertex and the anvil, fraction of size
  double time_limit = 0.02;        ///< simulated time limit per drop (unit: s)
  /// Follow the bodies this long after the first impact (unit: s); 0 = until the measurement
  /// is complete (bodies asleep or separated from the anvil).
  double after = 0.0;
  /// End each drop right after its first impact is decided (progeny collected as spawned)
  /// instead of following the bodies until no further event can matter. Used by validation,
  /// where only the first impact is measured.
  bool stop_after_first_impact = false;
  /// Record body snapshots every this much simulated time (unit: s); 0 = none.
  double snapshot_interval = 0.0;
  SimSettings settings;
};

/// Snapshot of one lane at one time.
struct LaneSnapshot {
  double time = 0.0;  ///< (unit: s)
  std::vector<BodyView> bodies;
};

/// Result for one dropped particle.
struct DropParticle {
  int lane = 0;
  bool broken = false;                                ///< broke at its first impact
  int events = 0;                                     ///< stressing events in its lane
  double absorbed_specific_energy = 0;                ///< specific energy of its first impact (unit: J/kg)
  double fracture_energy = 0;                         ///< its sampled fracture energy E_0 (unit: J/kg)
  double mass = 0;                                    ///< (unit: kg)
  double t10_target = 0;                              ///< model t10 of the breakage (mass %); 0 if unbroken
  double t10 = 0;                                     ///< realised t10 of its progeny, fragments + fines (mass %)
  double t10_resolved = 0;                            ///< realised t10 of its fragments only (mass %)
  int fragments = 0;                                  ///< bodies descending from it at the end
  std::vector<double> progeny_sizes, progeny_masses;  ///< fragments at the end (unit: m, kg)
  std::vector<double> fines_sizes, fines_masses;      ///< fines (unit: m, kg)
  double first_impact_time = -1;                      ///< (unit: s)
  /// Unbroken particles: kinetic energy at the end of the run / at impact (dimensionless).
  double rebound_energy_ratio = 0;
  /// Kinetic energy of all bodies of the lane at the end of the run (unit: J).
  double kinetic_energy_end = 0;
  double end_time = 0;  ///< (unit: s)
  std::uint64_t steps = 0;
  std::uint64_t state_hash = 0;
  int max_bodies = 1;
};

struct DropResult {
  std::vector<DropParticle> particles;
  std::vector<std::vector<ContactEvent>> events;           ///< per lane
  std::vector<std::vector<LaneSnapshot>> snapshots;        ///< per lane, if requested
  double initial_mass = 0, body_mass = 0, fines_mass = 0;  ///< (unit: kg)
  double mass_error_relative = 0;                          ///< |bodies + fines - initial| / initial at the end
  double max_mass_error_relative = 0;                      ///< the largest seen after any step of any lane
  double kinetic_energy_created = 0;                       ///< energy created by integration and replacement (unit: J)
  double impact_energy = 0;                                ///< sum of 1/2 m v^2 at impact (unit: J)
  std::uint64_t steps = 0;
  std::uint64_t state_hash = 0;  ///< combines every lane's hash in lane order
  double wall_seconds = 0;
  double lane_seconds = 0;  ///< sum of the lanes' wall times (unit: s)
  /// Sum of the lanes' thread CPU times (unit: s): a cost measure that other load on the
  /// machine does not inflate as much as wall time.
  double lane_cpu_seconds = 0;
  LaneTiming timing;   ///< summed over lanes (unit: s of CPU)
  int max_bodies = 0;  ///< largest body count of a lane
  int total_bodies_end = 0;
  int threads = 1;
};

/// One lane of a run_drops queue: lane `lane` of `specs[spec]`.
struct LaneJob {
  std::size_t spec = 0;
  int lane = 0;
};

/// The order in which run_drops' threads take `jobs` (indices into it): the lanes most likely to
/// break first, by their particle's fracture energy (Lane::first_fracture_energy) over the
/// spec's nominal specific impact energy v^2/2, ascending (ties in job order). A breaking lane
/// costs hundreds of times an unbroken one, so the long lanes start first and the short ones
/// fill the threads at the end. Only the wall time depends on it: each lane's result is its own.
std::vector<std::size_t> lane_order(const std::vector<DropSpec>& specs, const std::vector<LaneJob>& jobs);

/// Everything run_drops gathers from one lane.
struct LaneOutput {
  DropParticle particle;
  std::vector<ContactEvent> events;
  std::vector<LaneSnapshot> snapshots;  ///< empty unless the spec asks for snapshots
  LaneTiming timing;                    ///< (unit: s of CPU)
  double energy_created = 0;            ///< by integration and replacement (unit: J)
  double max_mass_error = 0;            ///< largest relative mass error after any step
  double t_start = 0, t_end = 0;        ///< wall clock from the start of the run (unit: s)
  double cpu_seconds = 0;               ///< thread CPU time of the lane (unit: s)
};

/// Runs lane `job` of `specs` and times it from `t0` (wall) and by the thread's CPU clock.
LaneOutput run_timed_lane(const std::vector<DropSpec>& specs, const LaneJob& job, std::chrono::steady_clock::time_point t0);

/// Runs the lanes of a run_drops call somewhere else than on this process's threads (e.g. on
/// MPI ranks: src/parallel). Results must be those of run_timed_lane, whoever runs them.
class LaneExecutor {
public:
  virtual ~LaneExecutor() = default;
  /// Runs every job; `outputs[j]` (sized by the caller) receives job j's output, with
  /// t_start/t_end on this process's clock from `t0`. `threads` is the caller's thread count
  /// (0 = all cores). `progress(done, total)` is called from the calling thread; may be empty.
  /// Throws as run_drops does when a lane fails (InputError, bad_alloc, runtime_error), with
  /// the message "drop <lane>: <what>".
  virtual void run(const std::vector<DropSpec>& specs, const std::vector<LaneJob>& jobs, int threads,
                   std::chrono::steady_clock::time_point t0, std::vector<LaneOutput>& outputs,
                   const std::function<void(int, int)>& progress) = 0;
};

/// Makes run_drops hand its lanes to `executor` (not owned; nullptr = this process's threads,
/// the default). Not thread-safe: set it before any run starts.
void set_lane_executor(LaneExecutor* executor);

/// Runs the drops on `threads` threads (0 = all cores). `progress(done, total)` is called
/// from the calling thread when lanes finish (at most one call per finished lane; may be
/// empty); the calling thread only waits, so progress never delays the work.
DropResult run_drop(const DropSpec& spec, int threads = 0, const std::function<void(int, int)>& progress = {});

/// Runs several drop tests as one queue of lanes on `threads` threads: no barrier between
/// specs (e.g. the energies and materials of a validation). Same results per spec as
/// run_drop. `progress(done, total)` counts lanes over all specs.
std::vector<DropResult> run_drops(const std::vector<DropSpec>& specs, int threads = 0,
                                  const std::function<void(int, int)>& progress = {});

/// Everything one lane of a drop test produces.
struct LaneResult {
  DropParticle particle;
  std::vector<ContactEvent> events;
  std::vector<LaneSnapshot> snapshots;  ///< empty unless spec.snapshot_interval > 0
  LaneTiming timing;
  /// Energy created by integration and replacement (unit: J).
  double kinetic_energy_created = 0.0;
  /// Largest |bodies + fines - initial| / initial after any step (dimensionless).
  double max_mass_error = 0.0;
};

/// Runs lane `lane` of `spec` (exposed for tests and for other schedulers of the lanes).
LaneResult run_drop_lane(const DropSpec& spec, int lane);

/// Checks a drop test before its lanes run (count, impact velocity, size, settings); throws
/// InputError naming the problem.
void validate_drop_spec(const DropSpec& spec);

/// Uniformly random rotation from three uniform variates in [0, 1) (Shoemake).
Mat3 random_rotation(double u1, double u2, double u3);

}  // namespace breaksim::sim
