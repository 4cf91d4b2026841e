// Renderer speed: a 1280x720 frame of 5,000 Voronoi-like fragments (~20-30 faces each) above an
// anvil. Scene building, drawing (upload + rasterise, OSMesa llvmpipe), read-back and PNG
// encoding are timed separately; the last benchmark times the frame writer's caller side.
// "Time" is wall time, "CPU" the CPU time of the whole process (all llvmpipe and encoder threads),
// which depends much less on what else runs on a shared machine.
// Run: ./build/bench/bench_render --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// and again with MALLOC_TRIM_THRESHOLD_=1073741824 MALLOC_MMAP_THRESHOLD_=268435456 in the
// environment, which is what retain_freed_memory() (called by FrameWriter by default) sets.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

#include "render/demo_scene.hpp"
#include "render/frame_writer.hpp"
#include "render/gl_backend.hpp"
#include "render/png_io.hpp"
#include "render/scene_builder.hpp"

namespace {
using namespace breaksim::render;

const Snapshot& snapshot5000() {
  static const Snapshot s = [] {
    DemoSceneOptions o;
    o.fragments = 5000;
    o.planes = 40;  // ~26 faces per cell, mid-range of typical Voronoi cells
    return make_demo_snapshot(o);
  }();
  return s;
}

RenderSettings hd() { return RenderSettings{}; }  // 1280 x 720, colour by parent, annotations on

void scene_counters(benchmark::State& state, const Snapshot& s, const RenderScene& sc) {
  double faces = 0;
  for (const BodyState& b : s.bodies) faces += b.shape.faces.size();
  state.counters["fragments"] = static_cast<double>(s.bodies.size());
  state.counters["faces_per_fragment"] = faces / s.bodies.size();
  state.counters["triangles"] = static_cast<double>(sc.triangle_count());
}

void BM_BuildScene(benchmark::State& state) {
  const Snapshot& s = snapshot5000();
  for (auto _ : state) {
    RenderScene sc = build_scene(s, hd());
    benchmark::DoNotOptimize(sc.meshes.data());
  }
  scene_counters(state, s, build_scene(s, hd()));
}
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// What a frame loop does: the scene's buffers are reused from frame to frame.
void BM_BuildSceneReused(benchmark::State& state) {
  const Snapshot& s = snapshot5000();
  RenderScene sc;
  build_scene(s, hd(), sc);
  for (auto _ : state) {
    build_scene(s, hd(), sc);
    benchmark::DoNotOptimize(sc.vertices.data());
  }
}
BENCHMARK(BM_BuildSceneReused)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_Draw(benchmark::State& state) {
  const RenderScene sc = build_scene(snapshot5000(), hd());
  GlRenderer r(sc.width, sc.height);
  r.draw(sc);  // warm-up: shader compilation, buffer allocation
  for (auto _ : state) r.draw(sc);
  scene_counters(state, snapshot5000(), sc);
}
BENCHMARK(BM_Draw)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_DrawReadbackOverlay(benchmark::State& state) {
  const RenderScene sc = build_scene(snapshot5000(), hd());
  GlRenderer r(sc.width, sc.height);
  r.draw(sc);
  for (auto _ : state) {
    Image img = r.render(sc);
    benchmark::DoNotOptimize(img.pixels.data());
  }
}
BENCHMARK(BM_DrawReadbackOverlay)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  const RenderScene sc = build_scene(snapshot5000(), hd());
  GlRenderer r(sc.width, sc.height);
  const Image img = r.render(sc);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto png = encode_png(img, static_cast<int>(state.range(0)));
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["png_kB"] = bytes / 1024.0;
}
BENCHMARK(BM_EncodePng)->Arg(1)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// Caller-side cost of FrameWriter::write at steady state: scene (reused buffers) + draw +
// read-back + overlay + queueing, with PNG encoding (level 3) on the writer's thread. The writer is
// created before the timed loop; the final wait for the last PNGs is outside it.
void BM_FrameWriterWrite(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("breaksim_bench_frames_" + std::to_string(::getpid()));
  {
    FrameWriterOptions fo;
    fo.retain_freed_memory = false;  // the allocator setting is chosen for the whole run (see README)
    FrameWriter w(dir, hd(), fo);
    w.write(snapshot5000());  // warm-up
    for (auto _ : state) w.write(snapshot5000());
    w.finish();
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_FrameWriterWrite)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->Iterations(10);

// The same frame done synchronously on one thread (scene + draw + read-back + overlay + PNG
// level 3 + write): the reference the background encoder is compared with.
void BM_SynchronousFrame(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("breaksim_bench_sync_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  GlRenderer r(hd().width, hd().height);
  RenderScene sc;
  int i = 0;
  for (auto _ : state) {
    build_scene(snapshot5000(), hd(), sc);
    write_png(dir / frame_file_name(++i), r.render(sc), 3);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SynchronousFrame)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->Iterations(10);

}  // namespace

BENCHMARK_MAIN();
