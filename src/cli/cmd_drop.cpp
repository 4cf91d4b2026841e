#include "cli/cmd_drop.hpp"

#include <chrono>
#include <iostream>
#include <memory>
#include <unistd.h>

#include "cli/drop_frames.hpp"
#include "cli/drop_report.hpp"
#include "render/frame_writer.hpp"
#include "render/settings.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/units.hpp"
#include "scene/drop_scene.hpp"
#include "scene/materials.hpp"
#include "scene/vtk_output.hpp"

namespace breaksim::cli {
namespace {

struct DropOptions {
  std::string scene, out, material, size, shape, energy, velocity, height, after, vtk, vtk_interval = "0.1ms";
  std::string d_min, time_limit;
  std::string frames, frame_interval = "0.1ms", color_by = "parent", video;
  int frame_width = 1280, frame_height = 720;
  double probability = -1;
  int count = 0, threads = 0;
  long long seed = -1;
  bool quiet = false;
};

int run(const DropOptions& o) {
  scene::DropScene sc = o.scene.empty() ? scene::default_drop_scene() : scene::load_drop_scene(o.scene);
  if (!o.material.empty()) sc.spec.material = scene::load_material(o.material);
  if (!o.size.empty()) {
    sc.spec.size = parse_quantity(o.size, Dimension::Length, "--size");
    if (!(sc.spec.size > 0)) throw InputError("--size: must be positive");
  }
  if (!o.shape.empty()) scene::set_shape(sc, o.shape);
  if (o.count > 0) sc.spec.count = o.count;
  if (o.seed >= 0) sc.spec.seed = static_cast<std::uint64_t>(o.seed);
  if (!o.after.empty()) sc.spec.after = parse_quantity(o.after, Dimension::Time, "--after");
  if (!o.time_limit.empty()) sc.spec.time_limit = parse_quantity(o.time_limit, Dimension::Time, "--time-limit");
  if (!o.d_min.empty()) sc.spec.settings.d_min = parse_quantity(o.d_min, Dimension::Length, "--d-min");
  scene::ImpactChoice c;
  if (!o.energy.empty()) c.energy = parse_quantity(o.energy, Dimension::SpecificEnergy, "--energy");
  if (!o.velocity.empty()) c.velocity = parse_quantity(o.velocity, Dimension::Velocity, "--velocity");
  if (!o.height.empty()) c.height = parse_quantity(o.height, Dimension::Length, "--height");
  if (o.probability >= 0) c.probability = o.probability;
  if (!c.energy && !c.velocity && !c.height && !c.probability && (!o.material.empty() || !o.size.empty())) {
    c.probability = 0.5;  // the default energy belongs to the default material and size
  }
  scene::apply_impact(sc, c, "options");
  scene::validate_settings(sc.spec.settings, "options");
  if (sc.spec.settings.d_min >= sc.spec.size) throw InputError("--d-min: must be smaller than the particle size");
  if (!sc.warning.empty()) std::cerr << "breaksim: warning: " << sc.warning << "\n";
  if (!o.vtk.empty()) {
    sc.vtk_interval = parse_quantity(o.vtk_interval, Dimension::Time, "--vtk-interval");
    if (!(sc.vtk_interval > 0)) throw InputError("--vtk-interval: must be positive");
  }
  double frame_interval = 0;
  render::RenderSettings rs;
  if (!o.frames.empty()) {
    frame_interval = parse_quantity(o.frame_interval, Dimension::Time, "--frame-interval");
    if (!(frame_interval > 0)) throw InputError("--frame-interval: must be positive");
    if (!o.vtk.empty() && std::abs(frame_interval - sc.vtk_interval) > 1e-12 * frame_interval) {
      throw InputError("--frame-interval and --vtk-interval: give the same interval when writing both");
    }
    rs.width = o.frame_width;
    rs.height = o.frame_height;
    rs.color_mode = render::parse_color_mode(o.color_by);
    if (sc.camera_position) {
      rs.camera_mode = render::CameraMode::Explicit;
      rs.camera_position = *sc.camera_position;
      rs.camera_target = *sc.camera_target;
    }
    if (sc.camera_fov > 0) rs.fov_y = sc.camera_fov;
    render::check_writable_folder(o.frames);  // reported before the simulation starts
    if (!o.video.empty() && render::find_on_path("ffmpeg").empty()) {
      throw InputError("--video: ffmpeg is not installed (apt-get install ffmpeg); the frames alone need no ffmpeg");
    }
  } else if (!o.video.empty()) {
    throw InputError("--video needs --frames DIR");
  }
  sc.spec.snapshot_interval = !o.frames.empty() ? frame_interval : (o.vtk.empty() ? 0.0 : sc.vtk_interval);

  // Validate every output location before the simulation starts.
  StagedDir out(o.out.empty() ? sc.out_dir : o.out);
  std::unique_ptr<StagedDir> vtk;
  if (!o.vtk.empty()) vtk = std::make_unique<StagedDir>(o.vtk);

  const auto t0 = std::chrono::steady_clock::now();
  const bool tty = isatty(STDERR_FILENO) && !o.quiet;
  bool printed = false;
  // A progress line on a terminal, for runs longer than a second.
  auto progress = [&](int done, int total) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (el < 1.0 || !tty) return;
    std::cerr << "\rdrop: " << done << "/" << total << " particles, " << static_cast<int>(el) << " s" << std::flush;
    printed = true;
  };
  const sim::DropResult r = sim::run_drop(sc.spec, o.threads, progress);
  if (printed && tty) std::cerr << "\n";
  write_drop_outputs(out.staging(), sc, r);
  if (vtk) scene::write_vtk_series(vtk->staging(), r.snapshots, 3.0 * sc.spec.size);
  if (!o.frames.empty()) {
    const int n = write_drop_frames(o.frames, rs, r.snapshots, 3.0 * sc.spec.size);
    std::cerr << "drop: " << n << " frames in " << o.frames << "\n";
    if (!o.video.empty()) render::assemble_video(o.frames, o.video);
  }
  out.commit();
  if (vtk) vtk->commit();
  int broken = 0;
  for (const auto& p : r.particles) broken += p.broken;
  std::cerr << "drop: " << sc.spec.material.name << ", " << sc.spec.count << " particles at " << sc.nominal_energy
            << " J/kg: " << broken << " broken, mass error " << r.mass_error_relative << ", " << r.wall_seconds
            << " s wall on " << r.threads << " threads; results in " << (o.out.empty() ? sc.out_dir : o.out) << "\n";
  return 0;
}

}  // namespace

void add_drop_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DropOptions>();
  CLI::App* c = app.add_subcommand("drop", "Simulate a drop test (scene file or the built-in default)");
  c->add_option("--scene", o->scene, "Scene file (TOML); default: the paper's copper ore at P0 = 50 %");
  c->add_option("--out", o->out, "Output folder (default from the scene: results/drop)");
  c->add_option("--threads", o->threads, "Worker threads (default: all cores)");
  c->add_option("--seed", o->seed, "Random seed");
  c->add_option("--count", o->count, "Number of particles");
  c->add_option("--material", o->material, "Material preset or .toml path");
  c->add_option("--size", o->size, "Particle size (e.g. 5.47mm)");
  c->add_option("--shape", o->shape, "ore, cube, sphere or a mesh file (OBJ/STL/PLY)");
  c->add_option("--energy", o->energy, "Nominal specific impact energy v^2/2 (e.g. 445.3J/kg)");
  c->add_option("--velocity", o->velocity, "Impact velocity (e.g. 29.84m/s)");
  c->add_option("--height", o->height, "Drop height from rest (e.g. 45m)");
  c->add_option("--probability", o->probability, "Impact energy at this model breakage probability");
  c->add_option("--after", o->after, "Follow the bodies this long after the first impact (e.g. 2ms)");
  c->add_option("--time-limit", o->time_limit, "Simulated time limit per drop (e.g. 20ms)");
  c->add_option("--d-min", o->d_min, "Minimum fragment size (e.g. 0.25mm)");
  c->add_option("--vtk", o->vtk, "Also write VTK snapshots (ParaView) into this folder");
  c->add_option("--vtk-interval", o->vtk_interval, "Simulated time between VTK snapshots")->capture_default_str();
  c->add_option("--frames", o->frames, "Write PNG frames (off-screen OpenGL) into this folder");
  c->add_option("--frame-interval", o->frame_interval, "Simulated time between frames")->capture_default_str();
  c->add_option("--color-by", o->color_by, "Frame colours: parent, generation, size or energy")->capture_default_str();
  c->add_option("--frame-width", o->frame_width, "Frame width (px)")->capture_default_str();
  c->add_option("--frame-height", o->frame_height, "Frame height (px)")->capture_default_str();
  c->add_option("--video", o->video, "Assemble the frames into this video with ffmpeg (e.g. out.mp4)");
  c->add_flag("--quiet", o->quiet, "No progress line");
  c->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace breaksim::cli
