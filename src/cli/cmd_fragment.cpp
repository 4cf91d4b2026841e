#include "cli/cmd_fragment.hpp"
#include "cli/cli_common.hpp"
#include "cli/drop_report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <time.h>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "core/random.hpp"
#include "core/statistics.hpp"
#include "core/text.hpp"
#include "core/units.hpp"
#include "fragmenter/fragmenter.hpp"
#include "model/tavares.hpp"
#include "scene/materials.hpp"
#include "scene/fragment_job.hpp"
#include "scene/mesh.hpp"
#include "study/fragment_study.hpp"

namespace breaksim::cli {
namespace {

struct FragmentOptions {
  std::string material = "copper_ore";
  std::string size = "5.47mm";
  std::string energy, t10;
  std::string mesh = "ore";
  std::string d_min = "0.25mm";
  std::string impact;
  long long seed = 1;
  std::string settings;  // TOML file with a [fragmenter] table; empty: the defaults
  std::string out;
  bool force = false;
};

std::optional<Vec3> parse_impact(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const std::vector<double> v = parse_quantity_list(text, Dimension::Length, "--impact");
  if (v.size() != 3) throw InputError("--impact: expected x,y,z (unit: m)");
  return Vec3(v[0], v[1], v[2]);
}

std::string fragments_csv(const fragmenter::FragmentResult& r) {
  std::ostringstream s;
  s << std::setprecision(12);
  s << "id,volume_m3,mass_kg,sieve_size_m,cx_m,cy_m,cz_m,vertices\n";
  for (size_t i = 0; i < r.fragments.size(); ++i) {
    const auto& f = r.fragments[i];
    s << i << "," << f.volume << "," << f.mass << "," << f.sieve_size << "," << f.centroid.x() << "," << f.centroid.y() << ","
      << f.centroid.z() << "," << f.cell.vertices.size() << "\n";
  }
  return s.str();
}

std::string fragments_obj(const fragmenter::FragmentResult& r) {
  std::ostringstream s;
  s << std::setprecision(12) << "# breaksim fragment: one object per fragment, parent frame (unit: m)\n";
  size_t base = 1;
  for (size_t i = 0; i < r.fragments.size(); ++i) {
    const ConvexPolyhedron& c = r.fragments[i].cell;
    s << "o fragment_" << i << "\n";
    for (const Vec3& v : c.vertices) s << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& f : c.faces) {
      s << "f";
      for (int k : f) s << " " << base + static_cast<size_t>(k);
      s << "\n";
    }
    base += c.vertices.size();
  }
  return s.str();
}

std::string psd_csv(const fragmenter::PsdComparison& c) {
  std::ostringstream s;
  s << std::setprecision(10) << "size_m,target_passing_percent,passing_percent,resolved_passing_percent\n";
  for (size_t k = 0; k < c.sieves.size(); ++k) {
    s << c.sieves[k] << "," << c.target[k] << "," << c.passing[k] << "," << c.resolved_passing[k] << "\n";
  }
  return s.str();
}

int run_fragment(const FragmentOptions& o) {
  if (o.out.empty()) throw InputError("--out: an output folder is required");
  scene::FragmentJob job;
  job.material = o.material;
  job.size = parse_quantity(o.size, Dimension::Length, "--size");
  if (!o.energy.empty()) job.energy = parse_quantity(o.energy, Dimension::SpecificEnergy, "--energy");
  if (!o.t10.empty()) job.t10 = parse_quantity(o.t10, Dimension::Dimensionless, "--t10");
  job.mesh = o.mesh;
  job.d_min = parse_quantity(o.d_min, Dimension::Length, "--d-min");
  job.impact = parse_impact(o.impact);
  job.seed = static_cast<std::uint64_t>(o.seed);
  if (!o.settings.empty()) job.settings = scene::load_fragmenter_settings(o.settings);
  const scene::PreparedFragment s = scene::prepare_fragment(job);
  if (!s.warning.empty()) std::cerr << "breaksim: warning: " << s.warning << "\n";
  const fragmenter::FragmenterSettings& st = s.settings;
  const fragmenter::FragmentRequest& rq = s.request;

  StagedDir dir(o.out, "fragment", o.force);
  const auto t0 = std::chrono::steady_clock::now();
  const fragmenter::FragmentResult r = fragmenter::fragment(rq, st);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const fragmenter::PsdComparison c = fragmenter::compare_psd(r, rq.target, st.d_min, fragmenter::fine_sieves(s.size, st.d_min));

  double frag_mass = 0.0;
  for (const auto& f : r.fragments) frag_mass += f.mass;
  nlohmann::ordered_json j;
  j["material"] = s.material.name;
  j["size_m"] = s.size;
  j["seed"] = o.seed;
  j["d_min_m"] = st.d_min;
  j["parent_mass_kg"] = r.parent_mass;
  j["parent_volume_m3"] = r.parent_volume;
  j["fragment_mass_kg"] = frag_mass;
  j["fines_mass_kg"] = r.fines.mass;
  j["fines_lumped_mass_kg"] = r.fines.lumped_mass;
  j["n_fragments"] = r.fragments.size();
  j["n_cells"] = r.stats.cells;
  j["empty_cells"] = r.stats.empty_cells;
  j["tessellations"] = r.stats.tessellations;
  j["t10_target"] = c.t10_target;
  j["t10"] = c.t10;
  j["max_psd_error_points"] = c.max_error;
  j["max_resolved_psd_error_points"] = c.max_resolved_error;
  j["seconds"] = seconds;
  j["settings_file"] = o.settings;
  j["fragmenter"] = fragmenter_json(st);  // every setting used, d_min included
  write_file_atomic(dir.file("fragments.csv"), fragments_csv(r));
  write_file_atomic(dir.file("psd.csv"), psd_csv(c));
  write_file_atomic(dir.file("fragments.obj"), fragments_obj(r));
  write_file_atomic(dir.file("summary.json"), j.dump(2) + "\n");
  dir.commit();
  std::cout << r.fragments.size() << " fragments, t10 " << format_number(c.t10) << " % (target " << format_number(c.t10_target)
            << " %), max PSD error " << format_number(c.max_error) << " points, written to " << o.out << "\n";
  return 0;
}

struct StudyOptions {
  std::string materials = "copper_ore,limestone";
  std::string probabilities = "0.001,0.01,0.1,0.5,0.9,0.99";
  std::string extreme_t10 = "1,60";
  std::string extreme_material = "copper_ore";
  std::string size = "5.47mm";
  std::string d_min = "0.25mm";
  std::string mesh = "ore";
  int seeds = 20;
  std::string curves_out, cells_out;
  bool force = false;
  bool random_impact = false;
  std::string settings_file;  // TOML file with a [fragmenter] table; empty: the defaults below
  fragmenter::FragmenterSettings settings = [] {
    fragmenter::FragmenterSettings s;
    s.learn_shape = false;  // measured: the learned table made the fine-grid error worse (README)
    return s;
  }();
};

int run_study(const StudyOptions& o) {
  const double L = parse_quantity(o.size, Dimension::Length, "--size");
  if (!(L > 0)) throw InputError("--size: must be positive");
  fragmenter::FragmenterSettings st = o.settings;
  st.d_min = parse_quantity(o.d_min, Dimension::Length, "--d-min");
  if (!(st.d_min > 0 && st.d_min < L)) throw InputError("--d-min: must be in (0, size)");
  if (o.seeds < 1) throw InputError("--seeds: must be >= 1");
  // Output files are checked before the study: existing files are replaced only with --force.
  const std::filesystem::path curves_path =
      o.curves_out.empty() ? std::filesystem::path() : check_output_file(o.curves_out, o.force, "--curves");
  const std::filesystem::path cells_path =
      o.cells_out.empty() ? std::filesystem::path() : check_output_file(o.cells_out, o.force, "--cells");
  if (!curves_path.empty() && curves_path == cells_path) throw InputError("--curves and --cells: the same file");
  const scene::LoadedShape shape = scene::load_shape(o.mesh);
  const ConvexPolyhedron parent = scaled_to_sieve_size(shape.shape, L);

  std::vector<study::FragmentCase> cases;
  for (const std::string& name : split_list(o.materials, "--materials")) {
    const model::Material m = scene::load_material(name);
    for (double P : parse_quantity_list(o.probabilities, Dimension::Dimensionless, "--probabilities")) {
      if (!(P > 0 && P < 1)) throw InputError("--probabilities: " + format_number(P) + " is outside (0, 1)");
      const double E = model::energy_at_probability(m, L, P);
      cases.push_back({m, P, E, model::t10(m, L, E)});
    }
  }
  if (!o.extreme_t10.empty()) {
    const model::Material m = scene::load_material(o.extreme_material);
    for (double t : parse_quantity_list(o.extreme_t10, Dimension::Dimensionless, "--extreme-t10")) {
      if (!(t > 0 && t < 100)) throw InputError("--extreme-t10: " + format_number(t) + " is outside (0, 100)");
      cases.push_back({m, std::nan(""), std::nan(""), t});
    }
  }
  // Per case: the mean over the seeds of the passing (fragments + fines) at every size of the
  // fine grid against the target; the anchors; the seed-to-seed spread; the cost.
  std::ostringstream curves, cells_csv;
  cells_csv << "material,t10,seed,volume_fraction,size_over_L,planned_size_over_L\n";
  curves << std::setprecision(10) << "material,P,t10_target,size_m,size_over_L,target_percent,mean_percent,spread_sd_points\n";
  std::cout << "material,P,energy_J_per_kg,t10_target,seeds,max_mean_error_points,at_size_over_L,mean_t10_error_points,"
               "err_L1.2,err_L1.5,err_L2,err_L4,err_L10,max_spread_sd_points,mean_single_max_error_points,"
               "mean_fragments,mean_fines_percent,mean_tessellations,mean_tessellation_equivalents,mean_cpu_ms,"
               "median_cpu_ms\n";
  study::FragmentStudySetup setup;
  setup.parent = parent;
  setup.size = L;
  setup.settings = st;
  setup.seeds = o.seeds;
  setup.random_impact = o.random_impact;
  for (const study::FragmentCase& c : cases) {
    const study::FragmentCaseResult r = study::run_fragment_case(setup, c);
    for (const study::FragmentCell& f : r.cells) {
      cells_csv << c.material.name << "," << c.t10 << "," << f.seed << "," << f.volume_fraction << "," << f.size_over_L << ","
                << f.planned_size_over_L << "\n";
    }
    const std::string P = std::isnan(c.probability) ? std::string("") : format_number(c.probability);
    for (size_t k = 0; k < r.sieves.size(); ++k) {
      curves << c.material.name << "," << P << "," << format_number(c.t10) << "," << r.sieves[k] << "," << r.sieves[k] / L << ","
             << r.target[k] << "," << r.mean[k] << "," << r.spread_sd[k] << "\n";
    }
    auto anchor = [&](double ratio) {
      const std::optional<double> e = r.anchor_error(L, ratio);
      return e ? format_number(*e) : std::string("");
    };
    std::cout << c.material.name << "," << P << "," << (std::isnan(c.energy) ? std::string("") : format_number(c.energy)) << ","
              << format_number(c.t10) << "," << o.seeds << "," << format_number(r.max_mean_error) << ","
              << format_number(r.at_size_over_L) << "," << format_number(r.mean_t10_error) << "," << anchor(1.2) << ","
              << anchor(1.5) << "," << anchor(2) << "," << anchor(4) << "," << anchor(10) << "," << format_number(r.max_spread_sd)
              << "," << format_number(r.mean_single_max_error) << "," << format_number(r.mean_fragments) << ","
              << format_number(r.mean_fines_percent) << "," << format_number(r.mean_tessellations) << ","
              << format_number(r.mean_tessellation_equivalents) << "," << format_number(r.mean_cpu_ms) << ","
              << format_number(r.median_cpu_ms) << std::endl;
  }
  for (const auto& [path, text] : {std::pair{&curves_path, &curves}, std::pair{&cells_path, &cells_csv}}) {
    if (path->empty()) continue;
    std::filesystem::create_directories(path->parent_path());  // checked before the study
    write_file_atomic(*path, text->str());
  }
  return 0;
}

}  // namespace

void add_fragment_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<FragmentOptions>();
  CLI::App* c = app.add_subcommand("fragment", "Cut one particle into fragments following the model's progeny distribution");
  c->add_option("--material", o->material, "Preset name or material .toml (density, alpha, beta)")->capture_default_str();
  c->add_option("--size", o->size, "Parent sieve size L (unit suffix mm, m, um)")->capture_default_str();
  c->add_option("--energy", o->energy, "Specific impact energy (J/kg), in (0, Emax): gives t10 (eq. 6)");
  c->add_option("--t10", o->t10, "Target t10 (mass %), in (0, 100), instead of --energy");
  c->add_option("--mesh", o->mesh, "Parent shape: ore, cube, sphere or a mesh file (OBJ/STL/PLY)")->capture_default_str();
  c->add_option("--d-min", o->d_min, "Minimum fragment size; smaller cells go to the fines")->capture_default_str();
  c->add_option("--impact", o->impact, "Impact point x,y,z in the parent's frame (unit: m)");
  c->add_option("--seed", o->seed, "Seed of the random generator, 0 .. 2^63-1")
      ->check(integer_in(0, kMaxSeed))
      ->capture_default_str();
  c->add_option("--settings", o->settings,
                "TOML file with a [fragmenter] table: the fragmenter's settings (docs/fragmenter.md); d_min is --d-min's");
  c->add_option("--out", o->out, "Output folder (written atomically)")->required();
  add_force_flag(c, o->force);
  c->callback([o, &exit_code] { exit_code = run_fragment(*o); });
}

void add_fragment_study_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* c = app.add_subcommand("fragment-study", "Accuracy of the fragmenter against the model's progeny distribution");
  c->add_option("--materials", o->materials, "Comma-separated material presets")->capture_default_str();
  c->add_option("--probabilities", o->probabilities, "Breakage probabilities giving the energies")->capture_default_str();
  c->add_option("--extreme-t10", o->extreme_t10, "Extra targets at fixed t10 (mass %), empty for none")->capture_default_str();
  c->add_option("--extreme-material", o->extreme_material, "Material of the fixed-t10 targets")->capture_default_str();
  c->add_option("--size", o->size, "Parent sieve size L")->capture_default_str();
  c->add_option("--d-min", o->d_min, "Minimum fragment size")->capture_default_str();
  c->add_option("--mesh", o->mesh, "Parent shape")->capture_default_str();
  c->add_option("--seeds", o->seeds, "Seeds per case (1..n)")->check(integer_in(1, 100000))->capture_default_str();
  c->add_option("--curves", o->curves_out, "CSV file for the mean passing and spread at every size of the fine grid");
  c->add_flag("--random-impact", o->random_impact, "Impact at a surface point in a random direction per seed (as in a drop)");
  c->add_option("--cells", o->cells_out, "CSV file with every fragment's volume fraction, size and planned size");
  add_force_flag(c, o->force);
  // The fit settings: options over a --settings file's [fragmenter] table over the defaults.
  // `given` copies the value of each option that was on the command line onto the file's.
  auto given = std::make_shared<std::vector<std::function<void(fragmenter::FragmenterSettings&)>>>();
  auto fit = [&](const char* name, auto member, const char* doc) {
    CLI::Option* opt = c->add_option(name, o->settings.*member, doc)->capture_default_str();
    given->push_back([opt, member, o](fragmenter::FragmenterSettings& f) {
      if (opt->count() > 0) f.*member = o->settings.*member;
    });
  };
  using FS = fragmenter::FragmenterSettings;
  c->add_option("--settings", o->settings_file,
                "TOML file with a [fragmenter] table (docs/fragmenter.md); the options below override it, d_min is --d-min's");
  fit("--learn-shape", &FS::learn_shape, "Learn the shape factors of the parent shape (cached)");
  fit("--shape-factor", &FS::shape_factor, "Cell volume / sieve size^3 of the plan");
  fit("--uniform-in-piece", &FS::uniform_in_piece, "Plan: size uniform inside a piece of set length");
  fit("--cap-pieces", &FS::cap_pieces, "Largest pieces cut off by planes");
  fit("--cap-min-size", &FS::cap_min_size, "Plane cuts for planned sizes from this (L)");
  fit("--cap-angle-steps", &FS::cap_angle_steps, "Bisection steps on a cut's direction");
  fit("--coarse-cells", &FS::coarse_cells, "Fragments of the coarse level (0 = one level)");
  fit("--coarse-newton", &FS::coarse_newton_iterations, "Newton iterations of the coarse level");
  fit("--coarse-size-rounds", &FS::coarse_size_rounds, "Size-correction rounds of the coarse level");
  fit("--slab-size", &FS::slab_size, "Largest planned fragment seeded as a slab from this size (L)");
  fit("--slab-depth", &FS::slab_depth, "Slab seed depth along the shortest axis (0..1)");
  fit("--fine-newton", &FS::fine_newton_iterations, "Newton iterations of the fine level");
  fit("--volume-tolerance", &FS::volume_tolerance, "Relative cell-volume tolerance of the weight fit");
  fit("--own-cell-margin", &FS::own_cell_margin, "Initial weights keep each seed in its own cell (0 = off)");
  fit("--step-face-limit", &FS::step_face_limit, "Newton step bound: face shift / cell radius (0 = off)");
  c->callback([o, given, &exit_code] {
    if (!o->settings_file.empty()) {
      FS f = scene::load_fragmenter_settings(o->settings_file);
      for (const auto& apply : *given) apply(f);
      o->settings = f;
    }
    exit_code = run_study(*o);
  });
}

}  // namespace breaksim::cli
