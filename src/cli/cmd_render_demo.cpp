#include "cli/cmd_render_demo.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "render/demo_scene.hpp"
#include "render/frame_writer.hpp"

namespace breaksim::cli {
namespace {

struct RenderDemoOptions {
  std::string out;
  int fragments = 60;
  std::string color_by = "parent";
  int width = 1280, height = 720;
  int supersample = 1;
  std::uint64_t seed = 1;
};

int run_render_demo(const RenderDemoOptions& o) {
  render::RenderSettings st;
  st.width = o.width;
  st.height = o.height;
  st.supersample = o.supersample;
  st.color_mode = render::parse_color_mode(o.color_by);
  render::DemoSceneOptions d;
  d.fragments = o.fragments;
  d.seed = o.seed;
  const render::Snapshot snap = render::make_demo_snapshot(d);
  render::FrameWriter frames(o.out, st);  // validates the folder before any work
  const auto t0 = std::chrono::steady_clock::now();
  const int n = frames.write(snap);
  frames.finish();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << frames.frame_path(n).string() << " (" << o.width << "x" << o.height << ", " << snap.bodies.size()
            << " fragments, colour by " << o.color_by << ", " << ms << " ms)\n";
  return 0;
}

}  // namespace

void add_render_demo_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RenderDemoOptions>();
  CLI::App* c = app.add_subcommand("render-demo", "Render one frame of synthetic fragments above an anvil to DIR/frame_000001.png");
  c->add_option("--out", o->out, "Frames folder (created if needed)")->required();
  c->add_option("--fragments", o->fragments, "Number of fragments")->check(CLI::Range(0, 1000000))->capture_default_str();
  c->add_option("--color-by", o->color_by, "Colour mode")
      ->check(CLI::IsMember({"parent", "generation", "size", "energy"}))->capture_default_str();
  c->add_option("--width", o->width, "Image width (px)")->check(CLI::Range(16, 8192))->capture_default_str();
  c->add_option("--height", o->height, "Image height (px)")->check(CLI::Range(16, 8192))->capture_default_str();
  c->add_option("--supersample", o->supersample, "Antialiasing: draw at k x the size and average (1..4)")
      ->check(CLI::Range(1, 4))->capture_default_str();
  c->add_option("--seed", o->seed, "Seed of the synthetic scene")->capture_default_str();
  c->callback([o, &exit_code] { exit_code = run_render_demo(*o); });
}

}  // namespace breaksim::cli
