// Cost of one fragmentation against a plain Voro++ tessellation of the same parent with the
// same number of cells (the fragmenter's own seeds, no weights, no fitting), in the same run.
// Cases (5.47 mm ore shape, d_min 0.25 mm, seed 1): copper ore at 445.3 J/kg (P0 = 50 %), and the
// high-energy cases of about 300 cells, limestone at 261 J/kg and copper ore at 1848 J/kg.
// Run in Release:
//   ./build/bench/bench_fragmenter --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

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

Setup make_setup(const std::string& material, double energy) {
  const double L = 5.47e-3;
  const model::Material m = scene::load_material(material);
  fragmenter::FragmentRequest rq{scaled_to_sieve_size(scene::load_shape("ore").shape, L), m.density,
                                 model::progeny_distribution(m, L, model::t10(m, L, energy)), std::nullopt, 1};
  fragmenter::FragmenterSettings st;
  st.d_min = 0.25e-3;
  fragmenter::FragmentResult r = fragmenter::fragment(rq, st);
  return Setup{rq, st, r};
}

void fragment_parent(benchmark::State& state, const Setup* s) {
  int cells = 0, tess = 0;
  double equiv = 0;
  for (auto _ : state) {
    fragmenter::FragmentResult r = fragmenter::fragment(s->request, s->settings);
    cells = r.stats.cells;
    tess = r.stats.tessellations;
    equiv = r.stats.tessellation_equivalents;
    benchmark::DoNotOptimize(r);
  }
  state.counters["cells"] = cells;
  state.counters["tessellations"] = tess;
  state.counters["tess_equivalents"] = equiv;
}

void plain_voronoi(benchmark::State& state, const Setup* s) {
  for (auto _ : state) {
    std::vector<ConvexPolyhedron> c = fragmenter::voronoi_cells(s->request.parent, s->result.seeds);
    benchmark::DoNotOptimize(c);
  }
  state.counters["cells"] = static_cast<double>(s->result.seeds.size());
}

const int registered = [] {
  static const Setup copper445 = make_setup("copper_ore", 445.3);
  static const Setup limestone261 = make_setup("limestone", 261.0);
  static const Setup copper1848 = make_setup("copper_ore", 1848.0);
  for (const auto& [name, s] : {std::pair{"copper_ore_445", &copper445}, std::pair{"limestone_261", &limestone261},
                                std::pair{"copper_ore_1848", &copper1848}}) {
    benchmark::RegisterBenchmark((std::string("BM_FragmentParent/") + name).c_str(), fragment_parent, s)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("BM_PlainVoronoiSameCells/") + name).c_str(), plain_voronoi, s)
        ->Unit(benchmark::kMillisecond);
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
