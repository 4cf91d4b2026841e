// Cost of one fragmentation at the paper's settings (copper ore, 5.47 mm, 445.3 J/kg: P0 = 50 %,
// d_min 0.25 mm, built-in "ore" shape), against a plain Voro++ tessellation of the same parent
// with the same seeds and no weight fitting. Run in Release:
//   ./build/bench/bench_fragmenter --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "fragmenter/fragmenter.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"

namespace {

using namespace breaksim;

struct Setup {
  fragmenter::FragmentRequest request;
  fragmenter::FragmenterSettings settings;
  fragmenter::FragmentResult result;  // one run, for its seeds and cell count
};

const Setup& setup() {
  static const Setup s = [] {
    const double L = 5.47e-3;
    const model::Material m = scene::load_material("copper_ore");
    fragmenter::FragmentRequest rq{scaled_to_sieve_size(scene::load_shape("ore").shape, L), m.density,
                                   model::progeny_distribution(m, L, model::t10(m, L, 445.3)), std::nullopt, 1};
    fragmenter::FragmenterSettings st;
    st.d_min = 0.25e-3;
    fragmenter::FragmentResult r = fragmenter::fragment(rq, st);
    return Setup{rq, st, r};
  }();
  return s;
}

void BM_FragmentParent(benchmark::State& state) {
  const Setup& s = setup();
  int cells = 0, tess = 0;
  for (auto _ : state) {
    fragmenter::FragmentResult r = fragmenter::fragment(s.request, s.settings);
    cells = r.stats.cells;
    tess = r.stats.tessellations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["cells"] = cells;
  state.counters["tessellations"] = tess;
  state.counters["cells_per_s"] = benchmark::Counter(static_cast<double>(cells) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FragmentParent)->Unit(benchmark::kMillisecond);

void BM_PlainVoronoiSameSeeds(benchmark::State& state) {
  const Setup& s = setup();
  for (auto _ : state) {
    std::vector<ConvexPolyhedron> c = fragmenter::voronoi_cells(s.request.parent, s.result.seeds);
    benchmark::DoNotOptimize(c);
  }
  state.counters["cells"] = static_cast<double>(s.result.seeds.size());
  state.counters["cells_per_s"] =
      benchmark::Counter(static_cast<double>(s.result.seeds.size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlainVoronoiSameSeeds)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
