#include "sim/drop.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include <time.h>

#include <Eigen/Geometry>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/stop.hpp"
#include "core/random.hpp"
#include "core/size_distribution.hpp"
#include "model/tavares.hpp"

namespace breaksim::sim {

Mat3 random_rotation(double u1, double u2, double u3) {
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1), t1 = 2 * M_PI * u2, t2 = 2 * M_PI * u3;
  return Eigen::Quaterniond(b * std::cos(t2), a * std::sin(t1), a * std::cos(t1), b * std::sin(t2))
      .normalized()
      .toRotationMatrix();
}

namespace {
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Rethrows a lane's exception on the calling thread with its type, the message prefixed with the
// lane: bad input stays bad input (exit 2), an environment failure stays one (exit 3), anything
// else is rethrown as it was (bad_alloc, internal errors).
[[noreturn]] void rethrow_from_lane(const std::exception_ptr& e, int lane) {
  const std::string where = "drop " + std::to_string(lane) + ": ";
  try {
    std::rethrow_exception(e);
  } catch (const InputError& x) {
    throw InputError(where + x.what());
  } catch (const EnvironmentError& x) {
    throw EnvironmentError(where + x.what());
  }
}
}  // namespace

std::vector<std::size_t> lane_order(const std::vector<DropSpec>& specs, const std::vector<LaneJob>& jobs) {
  std::vector<double> key(jobs.size());
  for (size_t j = 0; j < jobs.size(); ++j) {
    const DropSpec& spec = specs[jobs[j].spec];
    const double e = 0.5 * spec.impact_velocity * spec.impact_velocity;
    key[j] =
        Lane::first_fracture_energy(spec.material, derive_seed(spec.seed, static_cast<std::uint64_t>(jobs[j].lane)), spec.size) /
        e;
  }
  std::vector<std::size_t> order(jobs.size());
  for (size_t j = 0; j < order.size(); ++j) order[j] = j;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] < key[b]; });
  return order;
}

LaneResult run_drop_lane(const DropSpec& spec, int lane_index) {
  LaneResult res;
  std::vector<LaneSnapshot>* snapshots = spec.snapshot_interval > 0 ? &res.snapshots : nullptr;
  const std::uint64_t lane_seed = derive_seed(spec.seed, static_cast<std::uint64_t>(lane_index));
  model::Rng rng(lane_seed);
  ConvexPolyhedron shape = scaled_to_sieve_size(spec.shape, spec.size);
  if (spec.random_orientation) {
    const double u1 = model::uniform_open01(rng), u2 = model::uniform_open01(rng), u3 = model::uniform_open01(rng);
    shape = transformed(shape, random_rotation(u1, u2, u3), Vec3::Zero());
  }
  double zmin = INFINITY;
  for (const Vec3& v : shape.vertices) zmin = std::min(zmin, v.z());
  const double gap = spec.start_gap * spec.size;
  shape = transformed(shape, Mat3::Identity(), Vec3(0, 0, gap - zmin));
  // Ballistic flight over the gap in closed form: v_impact^2 = v_start^2 + 2 g gap.
  const double g = spec.settings.gravity;
  const double v0 = std::sqrt(std::max(0.0, spec.impact_velocity * spec.impact_velocity - 2 * g * gap));

  Lane lane(spec.material, spec.settings, lane_seed, AnvilDefinition::box(std::max(0.02, 10 * spec.size)));
  InitialBody ib;
  ib.shape = shape;
  ib.velocity = Vec3(0, 0, -v0);
  ib.size = spec.size;
  const int id = lane.add(ib);
  // Validation ends at the first breakage: its progeny is collected as spawned, not built.
  lane.set_collect_progeny(spec.stop_after_first_impact);

  DropParticle& out = res.particle;
  out.lane = lane_index;
  out.mass = lane.initial_mass();
  out.fracture_energy = lane.bodies().front().initial_fracture_energy;
  double next_snap = 0;
  // Snapshots at the first step ending at or after each multiple of the interval: recording
  // never changes the steps, so a run with snapshots has the same state hash as one without.
  auto snap = [&] {
    if (snapshots && spec.snapshot_interval > 0 && lane.time() >= next_snap - 1e-12 * spec.snapshot_interval) {
      snapshots->push_back({lane.time(), lane.bodies()});
      while (next_snap <= lane.time() * (1 + 1e-12)) next_snap += spec.snapshot_interval;
    }
  };
  snap();
  // Kinetic energy at impact: the start state plus the work of gravity over the gap.
  const double ke_impact = lane.kinetic_energy() + lane.initial_mass() * g * gap;
  while (lane.time() < spec.time_limit) {
    double max_dt = spec.time_limit - lane.time();
    if (out.first_impact_time >= 0 && spec.after > 0) max_dt = std::min(max_dt, out.first_impact_time + spec.after - lane.time());
    if (max_dt < 1e-3 * spec.settings.min_time_step) break;  // at the time limit
    if (stop_requested()) throw StopRequested();
    lane.step(max_dt);
    out.max_bodies = std::max(out.max_bodies, lane.body_count());
    snap();
    if (out.first_impact_time < 0 && !lane.events().empty()) {
      const ContactEvent& e = lane.events().front();
      out.first_impact_time = e.time;
      out.broken = e.body_a == id && e.broke_a;
      out.absorbed_specific_energy = e.body_a == id ? e.specific_energy_a : e.specific_energy_b;
      out.t10_target = e.t10_a;
    }
    if (out.first_impact_time >= 0) {
      if (spec.stop_after_first_impact) {
        // Broken: the progeny is collected as spawned. Unbroken: at the end of its first contact,
        // where its rebound is measured.
        if (out.broken || lane.bodies_in_contact() == 0 || lane.quiescent()) break;
        continue;
      }
      if (spec.after > 0) {
        if (lane.time() >= out.first_impact_time + spec.after * (1 - 1e-12)) break;
      } else if (lane.quiescent()) {
        break;
      }
    }
  }
  out.end_time = lane.time();
  out.kinetic_energy_end = lane.kinetic_energy();
  if (!out.broken && ke_impact > 0) out.rebound_energy_ratio = out.kinetic_energy_end / ke_impact;
  out.steps = lane.steps();
  out.events = static_cast<int>(lane.events().size());
  for (const BodyView& b : lane.bodies()) {
    out.progeny_sizes.push_back(b.size);
    out.progeny_masses.push_back(b.mass);
  }
  for (const FinesRecord& f : lane.fines()) {
    out.fines_sizes.insert(out.fines_sizes.end(), f.sizes.begin(), f.sizes.end());
    out.fines_masses.insert(out.fines_masses.end(), f.masses.begin(), f.masses.end());
  }
  out.fragments = static_cast<int>(out.progeny_sizes.size());
  if (lane.broken_count() > 0) {
    std::vector<double> sizes = out.progeny_sizes, masses = out.progeny_masses;
    const double sieve = spec.size / 10.0;
    out.t10_resolved = passing_of({sieve}, sizes, masses)[0];
    sizes.insert(sizes.end(), out.fines_sizes.begin(), out.fines_sizes.end());
    masses.insert(masses.end(), out.fines_masses.begin(), out.fines_masses.end());
    out.t10 = passing_of({sieve}, sizes, masses)[0];
  }
  out.state_hash = lane.state_hash();
  res.events = lane.events();
  res.timing = lane.timing();
  res.kinetic_energy_created = lane.energy_created() + lane.replacement_energy_created();
  res.max_mass_error = lane.max_mass_error();
  return res;
}

void validate_drop_spec(const DropSpec& spec) {
  if (spec.count <= 0) throw InputError("count: must be at least 1");
  if (!(spec.impact_velocity > 0)) throw InputError("impact velocity: must be positive");
  if (!(spec.size > 0)) throw InputError("size: must be positive");
  validate_settings(spec.settings, "drop");
}

namespace {
LaneExecutor* g_executor = nullptr;
}  // namespace

void set_lane_executor(LaneExecutor* executor) { g_executor = executor; }

LaneOutput run_timed_lane(const std::vector<DropSpec>& specs, const LaneJob& job, std::chrono::steady_clock::time_point t0) {
  using SteadyClock = std::chrono::steady_clock;
  const DropSpec& spec = specs[job.spec];
  LaneOutput x;
  x.t_start = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  const double cpu0 = thread_cpu_seconds();
  LaneResult lr = run_drop_lane(spec, job.lane);
  x.particle = std::move(lr.particle);
  x.events = std::move(lr.events);
  x.snapshots = std::move(lr.snapshots);
  x.timing = lr.timing;
  x.energy_created = lr.kinetic_energy_created;
  x.max_mass_error = lr.max_mass_error;
  x.t_end = std::chrono::duration<double>(SteadyClock::now() - t0).count();
  x.cpu_seconds = thread_cpu_seconds() - cpu0;
  return x;
}

std::vector<DropResult> run_drops(const std::vector<DropSpec>& specs, int threads,
                                  const std::function<void(int, int)>& progress) {
  int total = 0;
  for (const DropSpec& spec : specs) {
    validate_drop_spec(spec);
    total += spec.count;
  }
  const int threads_asked = threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, total));
  using SteadyClock = std::chrono::steady_clock;
  const auto t0 = SteadyClock::now();
  // One queue of (spec, lane) jobs over every spec: no barrier between specs.
  std::vector<LaneJob> jobs;
  jobs.reserve(static_cast<size_t>(total));
  for (size_t k = 0; k < specs.size(); ++k)
    for (int i = 0; i < specs[k].count; ++i) jobs.push_back({k, i});
  std::vector<LaneOutput> outputs(jobs.size());
  if (g_executor) {
    g_executor->run(specs, jobs, threads_asked, t0, outputs, progress);
  } else {
    const std::vector<std::size_t> order = lane_order(specs, jobs);
    std::atomic<size_t> next{0};
    std::mutex mutex;  // guards done, error and the condition variable
    std::condition_variable cv;
    int done = 0;
    int error_lane = -1;
    std::exception_ptr first_error;  // rethrown with its type (InputError: exit 2, bad_alloc, ...)
    auto worker = [&] {
      for (size_t k = next++; k < jobs.size(); k = next++) {
        const size_t j = order[k];
        try {
          outputs[j] = run_timed_lane(specs, jobs[j], t0);
        } catch (...) {  // kept with its type: rethrown on the calling thread
          std::lock_guard<std::mutex> lock(mutex);
          if (!first_error) {
            first_error = std::current_exception();
            error_lane = jobs[j].lane;
          }
        }
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++done;
        }
        cv.notify_one();
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
    // The calling thread only waits: it wakes at each finished lane (or every 100 ms) to report
    // progress, and never holds a worker back.
    {
      std::unique_lock<std::mutex> lock(mutex);
      int reported = -1;
      while (done < total) {
        if (progress && done != reported) {
          reported = done;
          const int d = done;
          lock.unlock();
          progress(d, total);
          lock.lock();
        }
        cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return done >= total || (progress && done != reported); });
      }
    }
    for (auto& th : pool) th.join();
    if (progress) progress(total, total);
    if (first_error) rethrow_from_lane(first_error, error_lane);
  }

  std::vector<DropResult> results(specs.size());
  size_t j = 0;
  for (size_t k = 0; k < specs.size(); ++k) {
    const size_t n = static_cast<size_t>(specs[k].count);
    results[k].threads = threads;
    results[k].particles.resize(n);
    results[k].events.resize(n);
    if (specs[k].snapshot_interval > 0) results[k].snapshots.resize(n);
    for (size_t i = 0; i < n; ++i, ++j) {
      results[k].particles[i] = std::move(outputs[j].particle);
      results[k].events[i] = std::move(outputs[j].events);
      if (specs[k].snapshot_interval > 0) results[k].snapshots[i] = std::move(outputs[j].snapshots);
    }
  }
  j = 0;
  for (size_t k = 0; k < specs.size(); ++k) {
    const DropSpec& spec = specs[k];
    DropResult& r = results[k];
    Fnv1a h;
    double first = INFINITY, last = 0;
    for (size_t i = 0; i < r.particles.size(); ++i) {
      const DropParticle& p = r.particles[i];
      const LaneOutput& x = outputs[j++];
      r.initial_mass += p.mass;
      for (double m : p.progeny_masses) r.body_mass += m;
      for (double m : p.fines_masses) r.fines_mass += m;
      r.steps += p.steps;
      r.kinetic_energy_created += x.energy_created;
      r.max_mass_error_relative = std::max(r.max_mass_error_relative, x.max_mass_error);
      r.timing.bullet += x.timing.bullet;
      r.timing.breakage += x.timing.breakage;
      r.timing.fragmenter += x.timing.fragmenter;
      r.timing.collision += x.timing.collision;
      r.timing.solver += x.timing.solver;
      r.timing.pairs_processed += x.timing.pairs_processed;
      r.timing.pairs_skipped += x.timing.pairs_skipped;
      r.timing.pairs_probed += x.timing.pairs_probed;
      r.timing.step_bound_probes += x.timing.step_bound_probes;
      r.lane_seconds += x.t_end - x.t_start;
      r.lane_cpu_seconds += x.cpu_seconds;
      first = std::min(first, x.t_start);
      last = std::max(last, x.t_end);
      r.max_bodies = std::max(r.max_bodies, p.max_bodies);
      r.total_bodies_end += p.fragments;
      r.impact_energy += 0.5 * p.mass * spec.impact_velocity * spec.impact_velocity;
      h.add_word(p.state_hash);
    }
    r.state_hash = h.h;
    r.mass_error_relative = std::abs(r.body_mass + r.fines_mass - r.initial_mass) / r.initial_mass;
    // With one spec this is the wall time of the call; with several, the span of its lanes.
    r.wall_seconds = specs.size() == 1 ? std::chrono::duration<double>(SteadyClock::now() - t0).count() : last - first;
  }
  return results;
}

DropResult run_drop(const DropSpec& spec, int threads, const std::function<void(int, int)>& progress) {
  return std::move(run_drops({spec}, threads, progress).front());
}

}  // namespace breaksim::sim
