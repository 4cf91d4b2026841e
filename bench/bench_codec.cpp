// Cost of the MPI messages' encoding (src/parallel/codec.*) per lane, against the lane itself:
// what rank 0 spends on each lane it gathers. A validation-like lane at P0 = 0.9 (broken) and
// at P0 = 0.01 (unbroken), copper ore, 5.47 mm, d_min 0.25 mm.
#include <benchmark/benchmark.h>

#include "parallel/codec.hpp"
#include "scene/drop_scene.hpp"
#include "sim/drop.hpp"

namespace {

using namespace breaksim;

std::vector<sim::DropSpec> spec(double probability) {
  scene::DropScene sc = scene::default_drop_scene();
  sc.spec.count = 1;
  sc.spec.seed = 3;
  sc.spec.stop_after_first_impact = true;  // as in validate
  scene::ImpactChoice c;
  c.probability = probability;
  scene::apply_impact(sc, c, "bench");
  return {sc.spec};
}

void lane(benchmark::State& state, double probability) {
  const auto specs = spec(probability);
  for (auto _ : state) benchmark::DoNotOptimize(sim::run_timed_lane(specs, {0, 0}, std::chrono::steady_clock::now()));
}

void encode(benchmark::State& state, double probability) {
  const auto specs = spec(probability);
  const sim::LaneOutput o = sim::run_timed_lane(specs, {0, 0}, std::chrono::steady_clock::now());
  for (auto _ : state) benchmark::DoNotOptimize(parallel::encode_lane(0, o));
  state.counters["bytes"] = static_cast<double>(parallel::encode_lane(0, o).size());
  state.counters["fragments"] = o.particle.fragments;
}

void decode(benchmark::State& state, double probability) {
  const auto specs = spec(probability);
  const parallel::Bytes b = parallel::encode_lane(0, sim::run_timed_lane(specs, {0, 0}, std::chrono::steady_clock::now()));
  for (auto _ : state) {
    sim::LaneOutput o;
    benchmark::DoNotOptimize(parallel::decode_lane(b, o));
  }
}

BENCHMARK_CAPTURE(lane, broken, 0.9)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(lane, unbroken, 0.01)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(encode, broken, 0.9)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(encode, unbroken, 0.01)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(decode, broken, 0.9)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(decode, unbroken, 0.01)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
