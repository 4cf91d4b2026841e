#include "cli/cmd_render_demo.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/cli_common.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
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
  long long seed = 1;
  bool force = false;
};

int run_render_demo(const RenderDemoOptions& o) {
  render::RenderSettings st;
  st.width = o.width;
  st.height = o.height;
  st.supersample = o.supersample;
  st.color_mode = render::parse_color_mode(o.color_by);
  render::DemoSceneOptions d;
  d.fragments = o.fragments;
  d.seed = static_cast<std::uint64_t>(o.seed);
  render::validate(st);
  StagedDir dir(o.out, "render-demo", o.force);  // validates the folder before any work
  const render::Snapshot snap = render::make_demo_snapshot(d);
  render::FrameWriter frames(dir.staging(), st);
  const auto t0 = std::chrono::steady_clock::now();
  const int n = frames.write(snap);
  frames.finish();
  dir.commit();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << (dir.target() / frames.frame_path(n).filename()).string() << " (" << o.width << "x" << o.height << ", "
            << snap.bodies.size() << " fragments, colour by " << o.color_by << ", " << ms << " ms)\n";
  return 0;
}

}  // namespace

void add_render_demo_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RenderDemoOptions>();
  CLI::App* c =
      app.add_subcommand("render-demo", "Render one frame of synthetic fragments above an anvil to DIR/frame_000001.png");
  c->add_option("--out", o->out, "Frames folder (created if needed)")->required();
  c->add_option("--fragments", o->fragments, "Number of fragments")->check(integer_in(0, 100000))->capture_default_str();
  c->add_option("--color-by", o->color_by, "Colour mode")
      ->check(CLI::IsMember({"parent", "generation", "size", "energy"}))
      ->capture_default_str();
  c->add_option("--width", o->width, "Image width (px)")->check(integer_in(16, 8192))->capture_default_str();
  c->add_option("--height", o->height, "Image height (px)")->check(integer_in(16, 8192))->capture_default_str();
  c->add_option("--supersample", o->supersample, "Antialiasing: draw at k x the size and average (1..4)")
      ->check(integer_in(1, 4))
      ->capture_default_str();
  c->add_option("--seed", o->seed, "Seed of the synthetic scene, 0 .. 2^63-1")
      ->check(integer_in(0, kMaxSeed))
      ->capture_default_str();
  add_force_flag(c, o->force);
  c->callback([o, &exit_code] { exit_code = run_render_demo(*o); });
}

}  // namespace breaksim::cli
