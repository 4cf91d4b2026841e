#include "cli/cmd_drop.hpp"

#include <chrono>
#include <iostream>
#include <memory>
#include <unistd.h>

#include "cli/cli_common.hpp"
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
  double probability = 0.5;
  long long count = 48, threads = 0, seed = 1;
  bool quiet = false, force = false, allow_long = false;
  // Which options were given (CLI11 fills these after parsing).
  CLI::Option *count_opt = nullptr, *seed_opt = nullptr, *probability_opt = nullptr, *vtk_interval_opt = nullptr;
  std::vector<CLI::Option*> path_opts;  // --scene, --out, --vtk, --frames, --video, --shape, --material
};

int run(const DropOptions& o) {
  for (CLI::Option* opt : o.path_opts) {
    if (opt->count() && opt->as<std::string>().empty()) throw InputError(opt->get_name() + ": empty path");
  }
  scene::DropScene sc = o.scene.empty() ? scene::default_drop_scene() : scene::load_drop_scene(o.scene);
  if (!o.material.empty()) sc.spec.material = scene::load_material(o.material);
  if (!o.size.empty()) {
    sc.spec.size = parse_quantity(o.size, Dimension::Length, "--size");
    if (!(sc.spec.size > 0)) throw InputError("--size: must be positive");
    if (sc.spec.size > 1.0) throw InputError("--size: at most 1 m");
  }
  if (!o.shape.empty()) scene::set_shape(sc, o.shape);
  if (o.count_opt->count()) sc.spec.count = static_cast<int>(o.count);  // range-checked by CLI11
  if (o.seed_opt->count()) sc.spec.seed = static_cast<std::uint64_t>(o.seed);
  if (!o.after.empty()) {
    sc.spec.after = parse_quantity(o.after, Dimension::Time, "--after");
    if (!(sc.spec.after > 0)) throw InputError("--after: must be positive");
  }
  if (!o.time_limit.empty()) {
    sc.spec.time_limit = parse_quantity(o.time_limit, Dimension::Time, "--time-limit");
    if (!(sc.spec.time_limit > 0)) throw InputError("--time-limit: must be positive");
  }
  if (!o.d_min.empty()) {
    sc.spec.settings.d_min = parse_quantity(o.d_min, Dimension::Length, "--d-min");
    if (!(sc.spec.settings.d_min > 0)) throw InputError("--d-min: must be positive");
  }
  scene::ImpactChoice c;
  if (!o.energy.empty()) c.energy = parse_quantity(o.energy, Dimension::SpecificEnergy, "--energy");
  if (!o.velocity.empty()) c.velocity = parse_quantity(o.velocity, Dimension::Velocity, "--velocity");
  if (!o.height.empty()) c.height = parse_quantity(o.height, Dimension::Length, "--height");
  if (o.probability_opt->count()) {
    if (!(o.probability > 0 && o.probability < 1)) throw InputError("--probability: must be in (0, 1)");
    c.probability = o.probability;
  }
  if (!c.energy && !c.velocity && !c.height && !c.probability && (!o.material.empty() || !o.size.empty())) {
    c.probability = 0.5;  // the default energy belongs to the default material and size
  }
  scene::apply_impact(sc, c, "options");
  sim::validate_settings(sc.spec.settings, "options");
  scene::validate_run(sc.spec, "options");
  if (sc.spec.settings.d_min >= sc.spec.size) throw InputError("--d-min: must be smaller than the particle size");
  if (!sc.warning.empty()) std::cerr << "breaksim: warning: " << sc.warning << "\n";
  // VTK: --vtk or the scene's [output] vtk; the interval from --vtk-interval, else the scene's.
  const std::string vtk_dir = !o.vtk.empty() ? o.vtk : sc.vtk_dir;
  if (!vtk_dir.empty()) {
    if (o.vtk_interval_opt->count() || !(sc.vtk_interval > 0)) {
      sc.vtk_interval = parse_quantity(o.vtk_interval, Dimension::Time, "--vtk-interval");
      if (!(sc.vtk_interval > 0)) throw InputError("--vtk-interval: must be positive");
    }
  } else if (o.vtk_interval_opt->count()) {
    throw InputError("--vtk-interval needs --vtk DIR");
  } else if (sc.vtk_interval > 0) {
    throw InputError(sc.source + ": output.vtk_interval: no VTK output folder (give [output] vtk = \"DIR\" or --vtk DIR)");
  }
  double frame_interval = 0;
  render::RenderSettings rs;
  if (!o.frames.empty()) {
    frame_interval = parse_quantity(o.frame_interval, Dimension::Time, "--frame-interval");
    if (!(frame_interval > 0)) throw InputError("--frame-interval: must be positive");
    if (!vtk_dir.empty() && std::abs(frame_interval - sc.vtk_interval) > 1e-12 * frame_interval) {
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
    render::validate(rs);
  } else if (!o.video.empty()) {
    throw InputError("--video needs --frames DIR");
  }
  sc.spec.snapshot_interval = !o.frames.empty() ? frame_interval : (vtk_dir.empty() ? 0.0 : sc.vtk_interval);
  // Snapshots are kept in memory until the end: bound their number.
  if (sc.spec.snapshot_interval > 0) {
    const double horizon = sc.spec.after > 0 ? std::min(sc.spec.after, sc.spec.time_limit) : sc.spec.time_limit;
    const double snaps = horizon / sc.spec.snapshot_interval;
    if (snaps > 20000) {
      throw InputError(std::string(!o.frames.empty() ? "--frame-interval" : "--vtk-interval") + ": up to " +
                       std::to_string(static_cast<long long>(snaps)) + " snapshots per drop; at most 20000");
    }
  }
  scene::check_run_length(sc.spec, o.allow_long, "--allow-long-run");

  // Every output location is checked before the simulation starts.
  const std::string out_dir = o.out.empty() ? sc.out_dir : o.out;
  std::vector<std::pair<std::string, std::filesystem::path>> outputs = {{o.out.empty() ? "output.dir" : "--out", out_dir}};
  if (!vtk_dir.empty()) outputs.emplace_back(o.vtk.empty() ? "output.vtk" : "--vtk", vtk_dir);
  if (!o.frames.empty()) outputs.emplace_back("--frames", o.frames);
  if (!o.video.empty()) outputs.emplace_back("--video", o.video);
  check_distinct_outputs(outputs);
  StagedDir out(out_dir, "drop", o.force, outputs[0].first);
  std::unique_ptr<StagedDir> vtk, frames;
  if (!vtk_dir.empty()) vtk = std::make_unique<StagedDir>(vtk_dir, "drop-vtk", o.force, outputs[1].first);
  if (!o.frames.empty()) frames = std::make_unique<StagedDir>(o.frames, "drop-frames", o.force, "--frames");
  std::filesystem::path video;
  if (!o.video.empty()) video = check_output_file(o.video, o.force, "--video");
  if (frames) render::check_writable_folder(frames->staging());
  if (!video.empty() && render::find_on_path("ffmpeg").empty()) {
    throw EnvironmentError("--video: ffmpeg is not installed (apt-get install ffmpeg); the frames alone need no ffmpeg");
  }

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
  const sim::DropResult r = sim::run_drop(sc.spec, static_cast<int>(o.threads), progress);
  if (printed && tty) std::cerr << "\n";
  write_drop_outputs(out.staging(), sc, r);
  if (vtk) scene::write_vtk_series(vtk->staging(), r.snapshots, 3.0 * sc.spec.size);
  int nframes = 0;
  if (frames) nframes = write_drop_frames(frames->staging(), rs, r.snapshots, 3.0 * sc.spec.size);
  out.commit();
  if (vtk) vtk->commit();
  if (frames) {
    frames->commit();
    std::cerr << "drop: " << nframes << " frames in " << o.frames << "\n";
    if (!video.empty()) render::assemble_video(frames->target(), video);  // after the results are safe
  }
  int broken = 0;
  for (const auto& p : r.particles) broken += p.broken;
  std::cerr << "drop: " << sc.spec.material.name << ", " << sc.spec.count << " particles at " << sc.nominal_energy
            << " J/kg: " << broken << " broken, mass error " << r.mass_error_relative << ", " << r.wall_seconds << " s wall on "
            << r.threads << " threads; results in " << out_dir << "\n";
  return 0;
}

}  // namespace

void add_drop_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DropOptions>();
  CLI::App* c = app.add_subcommand("drop", "Simulate a drop test (scene file or the built-in default)");
  // Path options: given explicitly as '' is an error, not the default.
  auto path_option = [&](const std::string& name, std::string& var, const std::string& help) {
    CLI::Option* opt = c->add_option(name, var, help);
    o->path_opts.push_back(opt);
    return opt;
  };
  path_option("--scene", o->scene, "Scene file (TOML); default: the paper's copper ore at P0 = 50 %");
  path_option("--out", o->out, "Output folder (default from the scene: results/drop)");
  c->add_option("--threads", o->threads, "Worker threads (default: all cores)")->check(integer_in(0, 1024));
  o->seed_opt = c->add_option("--seed", o->seed, "Random seed, 0 .. 2^63-1")->check(integer_in(0, kMaxSeed));
  o->count_opt = c->add_option("--count", o->count, "Number of particles, 1 .. 100000")->check(integer_in(1, 100000));
  path_option("--material", o->material, "Material preset or .toml path");
  c->add_option("--size", o->size, "Particle size (e.g. 5.47mm)");
  path_option("--shape", o->shape, "ore, cube, sphere or a mesh file (OBJ/STL/PLY)");
  c->add_option("--energy", o->energy, "Nominal specific impact energy v^2/2 (e.g. 445.3J/kg)");
  c->add_option("--velocity", o->velocity, "Impact velocity (e.g. 29.84m/s)");
  c->add_option("--height", o->height, "Drop height from rest (e.g. 45m)");
  o->probability_opt =
      c->add_option("--probability", o->probability, "Impact energy at this model breakage probability, in (0, 1)");
  c->add_option("--after", o->after, "Follow the bodies this long after the first impact (e.g. 2ms)");
  c->add_option("--time-limit", o->time_limit, "Simulated time limit per drop (e.g. 20ms)");
  c->add_option("--d-min", o->d_min, "Minimum fragment size (e.g. 0.25mm)");
  path_option("--vtk", o->vtk, "Also write VTK snapshots (ParaView) into this folder");
  o->vtk_interval_opt =
      c->add_option("--vtk-interval", o->vtk_interval, "Simulated time between VTK snapshots")->capture_default_str();
  path_option("--frames", o->frames, "Write PNG frames (off-screen OpenGL) into this folder");
  c->add_option("--frame-interval", o->frame_interval, "Simulated time between frames")->capture_default_str();
  c->add_option("--color-by", o->color_by, "Frame colours: parent, generation, size or energy")->capture_default_str();
  c->add_option("--frame-width", o->frame_width, "Frame width (px)")->check(integer_in(16, 8192))->capture_default_str();
  c->add_option("--frame-height", o->frame_height, "Frame height (px)")->check(integer_in(16, 8192))->capture_default_str();
  path_option("--video", o->video, "Assemble the frames into this video with ffmpeg (e.g. out.mp4)");
  c->add_flag("--quiet", o->quiet, "No progress line");
  add_force_flag(c, o->force);
  c->add_flag("--allow-long-run", o->allow_long, "Run even if the estimated step count exceeds the bound");
  c->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace breaksim::cli
