// The messages between MPI ranks (src/parallel/codec.*), without MPI: a lane run from a decoded
// spec gives the lane of the original, and run_drops through an executor that sends every spec
// and output through the codec (lanes in reverse order) gives the result of the local queue.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.hpp"
#include "parallel/codec.hpp"
#include "scene/drop_scene.hpp"
#include "sim/drop.hpp"

namespace breaksim::parallel {
namespace {

sim::DropSpec small_spec(int count) {
  scene::DropScene sc = scene::default_drop_scene();
  sc.spec.count = count;
  sc.spec.seed = 11;
  sc.spec.time_limit = 3e-4;
  sc.spec.snapshot_interval = 5e-5;
  sc.spec.settings.d_min = 1e-3;
  sc.spec.settings.restitution = 0.4;  // not the defaults: they must travel
  sc.spec.settings.step_bound = sim::StepBound::OwnSize;
  scene::ImpactChoice c;
  c.probability = 0.9;
  scene::apply_impact(sc, c, "test");
  return sc.spec;
}

// Runs the lanes in reverse order, each from a decoded copy of the specs, and decodes each output.
class LoopbackExecutor : public sim::LaneExecutor {
public:
  std::size_t lanes = 0, bytes = 0;
  void run(const std::vector<sim::DropSpec>& specs, const std::vector<sim::LaneJob>& jobs, int threads,
           std::chrono::steady_clock::time_point t0, std::vector<sim::LaneOutput>& outputs,
           const std::function<void(int, int)>&) override {
    std::vector<sim::DropSpec> copy;
    int t = -1;
    decode_specs(encode_specs(specs, threads), copy, t);
    EXPECT_EQ(t, threads);
    for (std::size_t j = jobs.size(); j-- > 0;) {
      const Bytes b = encode_lane(j, sim::run_timed_lane(copy, jobs[j], t0));
      bytes += b.size();
      sim::LaneOutput o;
      EXPECT_EQ(decode_lane(b, o), j);
      outputs[j] = std::move(o);
      ++lanes;
    }
  }
};

void expect_same_particle(const sim::DropParticle& a, const sim::DropParticle& b) {
  EXPECT_EQ(a.lane, b.lane);
  EXPECT_EQ(a.broken, b.broken);
  EXPECT_EQ(a.events, b.events);
  EXPECT_EQ(a.absorbed_specific_energy, b.absorbed_specific_energy);
  EXPECT_EQ(a.fracture_energy, b.fracture_energy);
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.t10_target, b.t10_target);
  EXPECT_EQ(a.t10, b.t10);
  EXPECT_EQ(a.t10_resolved, b.t10_resolved);
  EXPECT_EQ(a.fragments, b.fragments);
  EXPECT_EQ(a.progeny_sizes, b.progeny_sizes);
  EXPECT_EQ(a.progeny_masses, b.progeny_masses);
  EXPECT_EQ(a.fines_sizes, b.fines_sizes);
  EXPECT_EQ(a.fines_masses, b.fines_masses);
  EXPECT_EQ(a.first_impact_time, b.first_impact_time);
  EXPECT_EQ(a.rebound_energy_ratio, b.rebound_energy_ratio);
  EXPECT_EQ(a.kinetic_energy_end, b.kinetic_energy_end);
  EXPECT_EQ(a.end_time, b.end_time);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.state_hash, b.state_hash);
  EXPECT_EQ(a.max_bodies, b.max_bodies);
}

TEST(Codec, RunDropsThroughTheCodecGivesTheLocalResult) {
  sim::DropSpec other = small_spec(2);
  other.seed = 5;
  other.snapshot_interval = 0;
  const std::vector<sim::DropSpec> specs = {small_spec(3), other};
  const std::vector<sim::DropResult> local = sim::run_drops(specs, 2);
  LoopbackExecutor loop;
  sim::set_lane_executor(&loop);
  const std::vector<sim::DropResult> remote = sim::run_drops(specs, 2);
  sim::set_lane_executor(nullptr);
  EXPECT_EQ(loop.lanes, 5u);
  ASSERT_EQ(local.size(), remote.size());
  int broken = 0;
  for (std::size_t k = 0; k < local.size(); ++k) {
    const sim::DropResult &a = local[k], &b = remote[k];
    EXPECT_EQ(a.state_hash, b.state_hash);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.initial_mass, b.initial_mass);
    EXPECT_EQ(a.body_mass, b.body_mass);
    EXPECT_EQ(a.fines_mass, b.fines_mass);
    EXPECT_EQ(a.kinetic_energy_created, b.kinetic_energy_created);
    EXPECT_EQ(a.max_mass_error_relative, b.max_mass_error_relative);
    EXPECT_EQ(a.timing.pairs_processed, b.timing.pairs_processed);
    ASSERT_EQ(a.particles.size(), b.particles.size());
    for (std::size_t i = 0; i < a.particles.size(); ++i) {
      expect_same_particle(a.particles[i], b.particles[i]);
      broken += a.particles[i].broken;
      ASSERT_EQ(a.events[i].size(), b.events[i].size());
      for (std::size_t e = 0; e < a.events[i].size(); ++e) {
        EXPECT_EQ(a.events[i][e].time, b.events[i][e].time);
        EXPECT_EQ(a.events[i][e].energy, b.events[i][e].energy);
        EXPECT_EQ(a.events[i][e].broke_a, b.events[i][e].broke_a);
      }
    }
    ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
    for (std::size_t i = 0; i < a.snapshots.size(); ++i) {
      ASSERT_EQ(a.snapshots[i].size(), b.snapshots[i].size());
      for (std::size_t s = 0; s < a.snapshots[i].size(); ++s) {
        const auto &x = a.snapshots[i][s], &y = b.snapshots[i][s];
        EXPECT_EQ(x.time, y.time);
        ASSERT_EQ(x.bodies.size(), y.bodies.size());
        for (std::size_t n = 0; n < x.bodies.size(); ++n) {
          EXPECT_EQ(x.bodies[n].id, y.bodies[n].id);
          EXPECT_EQ(x.bodies[n].parent, y.bodies[n].parent);
          EXPECT_EQ(x.bodies[n].mass, y.bodies[n].mass);
          EXPECT_TRUE(x.bodies[n].position == y.bodies[n].position);
          EXPECT_TRUE(x.bodies[n].rotation == y.bodies[n].rotation);
          EXPECT_TRUE(x.bodies[n].angular_velocity == y.bodies[n].angular_velocity);
          EXPECT_EQ(x.bodies[n].local_shape.vertices.size(), y.bodies[n].local_shape.vertices.size());
          EXPECT_EQ(x.bodies[n].local_shape.faces, y.bodies[n].local_shape.faces);
        }
      }
    }
  }
  EXPECT_GT(broken, 0);  // the outputs carry fragments and fines
  EXPECT_FALSE(local[0].snapshots.empty());
}

TEST(Codec, ADecodedSpecKeepsEveryNonDefaultSetting) {
  const sim::DropSpec s = small_spec(1);
  std::vector<sim::DropSpec> d;
  int threads = 0;
  decode_specs(encode_specs({s}, 3), d, threads);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(threads, 3);
  EXPECT_EQ(d[0].settings.restitution, 0.4);
  EXPECT_EQ(d[0].settings.step_bound, sim::StepBound::OwnSize);
  EXPECT_EQ(d[0].material.name, s.material.name);
  EXPECT_EQ(d[0].material.alpha, s.material.alpha);
  EXPECT_EQ(d[0].impact_velocity, s.impact_velocity);
  EXPECT_EQ(d[0].seed, s.seed);
  EXPECT_EQ(d[0].shape.faces, s.shape.faces);
  EXPECT_EQ(d[0].time_limit, s.time_limit);
  EXPECT_EQ(d[0].snapshot_interval, s.snapshot_interval);
}

TEST(Codec, ForeignOrTruncatedMessagesAreBadInput) {
  std::vector<sim::DropSpec> d;
  int threads = 0;
  sim::LaneOutput o;
  EXPECT_THROW(decode_specs(Bytes{1, 2, 3}, d, threads), InputError);
  Bytes b = encode_specs({small_spec(1)}, 1);
  b.resize(b.size() / 2);
  EXPECT_THROW(decode_specs(b, d, threads), InputError);
  EXPECT_THROW(decode_lane(encode_specs({small_spec(1)}, 1), o), InputError);
  char kind = 0;
  std::string message;
  EXPECT_EQ(decode_error(encode_error(7, 'i', "size: must be positive"), kind, message), 7u);
  EXPECT_EQ(kind, 'i');
  EXPECT_EQ(message, "size: must be positive");
}

}  // namespace
}  // namespace breaksim::parallel
