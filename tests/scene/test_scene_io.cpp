// Direct tests of the scene module's readers and writers: TomlReader (strict keys, units),
// the drop-scene file and impact choices, and the VTK series writer.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "scene/drop_scene.hpp"
#include "scene/fragment_job.hpp"
#include "scene/internal/toml_reader.hpp"
#include "scene/vtk_output.hpp"

namespace breaksim::scene {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("breaksim_scene_io_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string write_file(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs f, expects InputError whose message contains every needle.
template <class F>
void expect_input_error(F f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    for (const std::string& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

TEST(TomlReader, QuantitiesNumbersAndUnits) {
  const toml::table t = toml::parse(R"(size = "5.47 mm"
bare = 0.25
n = 3
name = "ore"
flag = true
v = [1.0, 2, 3.5]
[sub]
e = "2 kJ/kg"
)");
  TomlReader r(t, "f.toml");
  EXPECT_DOUBLE_EQ(r.quantity("size", Dimension::Length), 5.47e-3);
  EXPECT_DOUBLE_EQ(r.quantity("bare", Dimension::Length), 0.25);  // a bare number is SI
  EXPECT_EQ(r.integer_opt("n"), 3);
  EXPECT_EQ(r.string("name"), "ore");
  EXPECT_EQ(r.boolean_opt("flag"), true);
  EXPECT_EQ(r.number_array("v", 3), (std::vector<double>{1.0, 2.0, 3.5}));
  EXPECT_FALSE(r.quantity_opt("absent", Dimension::Time).has_value());
  auto sub = r.table_opt("sub");
  ASSERT_TRUE(sub.has_value());
  EXPECT_DOUBLE_EQ(sub->quantity("e", Dimension::SpecificEnergy), 2000.0);
  sub->reject_unknown();
  r.reject_unknown();  // every key was read
}

TEST(TomlReader, ErrorsNameTheFileAndTheFullKey) {
  const toml::table t = toml::parse("size = \"5 kg\"\nn = \"x\"\n[sub]\nunknown_key = 1\nv = [1, 2]\n");
  TomlReader r(t, "f.toml");
  expect_input_error([&] { r.quantity("size", Dimension::Length); }, {"f.toml", "size", "unit 'kg'"});
  expect_input_error([&] { r.integer_opt("n"); }, {"f.toml", "n"});
  expect_input_error([&] { r.quantity("missing", Dimension::Length); }, {"f.toml", "missing"});
  auto sub = r.table_opt("sub");
  ASSERT_TRUE(sub.has_value());
  expect_input_error([&] { sub->number_array("v", 3); }, {"sub.v"});
  expect_input_error([&] { sub->reject_unknown(); }, {"f.toml", "sub.unknown_key"});
  EXPECT_EQ(sub->at("x").find("f.toml"), 0u);
}

TEST(TomlReader, FileErrorsGiveTheLine) {
  const fs::path d = temp_dir("toml");
  expect_input_error([&] { parse_toml_file(write_file(d / "bad.toml", "a = 1\nb = = 2\n")); }, {"bad.toml", "2"});
  expect_input_error([&] { parse_toml_file((d / "missing.toml").string()); }, {"missing.toml"});
  expect_input_error([&] { parse_toml_file(d.string()); }, {d.string()});  // a folder
  const std::string big(kMaxTomlFileBytes + 10, '#');
  expect_input_error([&] { parse_toml_file(write_file(d / "big.toml", big)); }, {"big.toml"});
  EXPECT_EQ(parse_toml_file(write_file(d / "ok.toml", "x = 2\n"))["x"].value<int64_t>(), 2);
  fs::remove_all(d);
}

TEST(DropScene, DefaultIsThePapersCopperOreAtHalfProbability) {
  const DropScene sc = default_drop_scene();
  EXPECT_EQ(sc.spec.material.name, "copper_ore");
  EXPECT_DOUBLE_EQ(sc.spec.size, 5.47e-3);
  EXPECT_EQ(sc.spec.count, 48);
  EXPECT_EQ(sc.spec.seed, 1u);
  EXPECT_NEAR(sc.nominal_energy, 445.3, 0.1);  // the paper's E50 of copper ore at 5.47 mm
  EXPECT_NEAR(sc.spec.impact_velocity, std::sqrt(2 * sc.nominal_energy), 1e-12);
}

TEST(DropScene, FileKeysOverrideTheDefault) {
  const fs::path d = temp_dir("scene");
  const std::string path = write_file(d / "s.toml", R"(material = "limestone"
size = "4 mm"
count = 3
seed = 9
velocity = "10 m/s"
time_limit = "2 ms"
[output]
dir = "out_here"
[settings]
restitution = 0.4
)");
  const DropScene sc = load_drop_scene(path);
  EXPECT_EQ(sc.source, path);
  EXPECT_EQ(sc.spec.material.name, "limestone");
  EXPECT_DOUBLE_EQ(sc.spec.size, 4e-3);
  EXPECT_EQ(sc.spec.count, 3);
  EXPECT_EQ(sc.spec.seed, 9u);
  EXPECT_DOUBLE_EQ(sc.spec.impact_velocity, 10.0);
  EXPECT_DOUBLE_EQ(sc.nominal_energy, 50.0);  // v^2 / 2
  EXPECT_DOUBLE_EQ(sc.spec.time_limit, 2e-3);
  EXPECT_EQ(sc.out_dir, "out_here");
  EXPECT_DOUBLE_EQ(sc.spec.settings.restitution, 0.4);
  expect_input_error([&] { load_drop_scene(write_file(d / "u.toml", "colour = 1\n")); }, {"u.toml", "colour"});
  expect_input_error([&] { load_drop_scene(write_file(d / "r.toml", "[settings]\nrestitution = 2\n")); },
                     {"r.toml", "settings.restitution"});
  expect_input_error([&] { load_drop_scene(write_file(d / "two.toml", "velocity = 3\nheight = 1\n")); }, {"two.toml"});
  fs::remove_all(d);
}

// A [fragmenter] table is read through the fragmenter's field table into the simulation's
// settings; d_min and impact_refinement stay the simulation's, unknown keys and bad values are
// refused with the key's full name.
TEST(DropScene, FragmenterTableReachesTheSimulationsSettings) {
  const fs::path d = temp_dir("fragmenter");
  const std::string path = write_file(d / "s.toml", R"(d_min = "0.4 mm"
[settings]
impact_refinement = 0.5
[fragmenter]
max_cells = 3000
cap_pieces = 2
cap_min_size = 0.5
uniform_in_piece = false
volume_tolerance = "0.02"
fines_classes = 3
)");
  const DropScene sc = load_drop_scene(path);
  const fragmenter::FragmenterSettings& f = sc.spec.settings.fragmenter;
  EXPECT_EQ(f.max_cells, 3000);
  EXPECT_EQ(f.cap_pieces, 2);
  EXPECT_EQ(f.cap_min_size, 0.5);
  EXPECT_FALSE(f.uniform_in_piece);
  EXPECT_EQ(f.volume_tolerance, 0.02);
  EXPECT_EQ(f.fines_classes, 3);
  EXPECT_EQ(f.coarse_cells, fragmenter::FragmenterSettings{}.coarse_cells);  // the others keep their defaults
  // What the lanes pass to the fragmenter: these, with the simulation's d_min and impact_refinement.
  const fragmenter::FragmenterSettings passed = sim::fragmenter_settings(sc.spec.settings);
  EXPECT_EQ(passed.d_min, 0.4e-3);
  EXPECT_EQ(passed.impact_refinement, 0.5);
  EXPECT_EQ(passed.max_cells, 3000);
  // Without a table: the defaults.
  EXPECT_EQ(load_drop_scene(write_file(d / "none.toml", "count = 2\n")).spec.settings.fragmenter.max_cells, 4000);
  const std::vector<std::pair<std::string, std::vector<std::string>>> bad = {
      {"[fragmenter]\nd_min = \"1 mm\"\n", {"fragmenter.d_min", "scene's d_min"}},
      {"[fragmenter]\nimpact_refinement = 2\n", {"fragmenter.impact_refinement", "settings.impact_refinement"}},
      {"[fragmenter]\nwobble = 1\n", {"fragmenter.wobble", "unknown key"}},
      {"[fragmenter]\nmax_cells = 1\n", {"fragmenter.max_cells", "[2, 200000]"}},
      {"[fragmenter]\nmax_cells = 4294967297\n", {"fragmenter.max_cells", "[2, 200000]"}},
      {"[fragmenter]\ncap_pieces = 1.5\n", {"fragmenter.cap_pieces", "integer"}},
      {"[fragmenter]\nslab_depth = 1\n", {"fragmenter.slab_depth", "(0, 1)"}},
      {"[fragmenter]\nown_cell_margin = -0.1\n", {"fragmenter.own_cell_margin", "[0, 1)"}},
      {"[fragmenter]\nlearn_shape = 1\n", {"fragmenter.learn_shape", "true or false"}},
      {"[fragmenter]\ncap_min_size = \"2 mm\"\n", {"fragmenter.cap_min_size"}},
      {"fragmenter = 3\n", {"fragmenter", "table"}},
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    const std::string file = write_file(d / ("bad" + std::to_string(i) + ".toml"), bad[i].first);
    std::vector<std::string> needles = bad[i].second;
    needles.push_back(file);
    try {
      load_drop_scene(file);
      ADD_FAILURE() << bad[i].first << ": no InputError";
    } catch (const InputError& e) {
      for (const std::string& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
    }
  }
  fs::remove_all(d);
}

// The `fragment` command's settings file: one [fragmenter] table, d_min from --d-min.
TEST(FragmentJob, SettingsFileReachesThePreparedSettings) {
  const fs::path d = temp_dir("fragment_settings");
  const std::string path = write_file(d / "f.toml", "[fragmenter]\nimpact_refinement = 0\nfines_cells = 7\n");
  FragmentJob job;
  job.t10 = 10.0;
  job.d_min = 0.3e-3;
  job.settings = load_fragmenter_settings(path);
  EXPECT_EQ(job.settings.impact_refinement, 0.0);
  EXPECT_EQ(job.settings.fines_cells, 7);
  const PreparedFragment p = prepare_fragment(job);
  EXPECT_EQ(p.settings.fines_cells, 7);
  EXPECT_EQ(p.settings.impact_refinement, 0.0);
  EXPECT_EQ(p.settings.d_min, 0.3e-3);  // --d-min's
  expect_input_error([&] { load_fragmenter_settings(write_file(d / "dm.toml", "[fragmenter]\nd_min = 0.001\n")); },
                     {"dm.toml", "fragmenter.d_min", "--d-min"});
  expect_input_error([&] { load_fragmenter_settings(write_file(d / "e.toml", "")); }, {"e.toml", "[fragmenter]"});
  expect_input_error([&] { load_fragmenter_settings(write_file(d / "top.toml", "count = 3\n[fragmenter]\n")); },
                     {"top.toml", "count", "unknown key"});
  expect_input_error([&] { load_fragmenter_settings(write_file(d / "r.toml", "[fragmenter]\nfine_fit_mass = 2\n")); },
                     {"r.toml", "fragmenter.fine_fit_mass", "[0, 1]"});
  fs::remove_all(d);
}

TEST(DropScene, ImpactChoices) {
  DropScene sc = default_drop_scene();
  ImpactChoice h;
  h.height = 1.0;
  apply_impact(sc, h, "test");
  EXPECT_NEAR(sc.spec.impact_velocity, std::sqrt(2 * 9.81 * 1.0), 1e-2);  // from rest, no drag
  ImpactChoice e;
  e.energy = 200.0;
  apply_impact(sc, e, "test");
  EXPECT_NEAR(sc.spec.impact_velocity, 20.0, 1e-12);  // sqrt(2 x 200)
  ImpactChoice both;
  both.energy = 200.0;
  both.velocity = 3.0;
  expect_input_error([&] { apply_impact(sc, both, "here"); }, {"here"});
  ImpactChoice too_high;
  too_high.energy = 1e9;
  expect_input_error([&] { apply_impact(sc, too_high, "here"); }, {"here"});
  EXPECT_EQ(parse_step_bound("own_size", "w"), sim::StepBound::OwnSize);
  EXPECT_EQ(parse_contact_energy("centroid", "w"), sim::ContactEnergy::CentroidApproach);
  expect_input_error([&] { parse_step_bound("fast", "settings.step_bound"); }, {"settings.step_bound", "own_size"});
}

TEST(DropScene, RunLengthBound) {
  DropScene sc = default_drop_scene();
  sc.spec.time_limit = 1e-3;
  const double n = estimated_steps(sc.spec);
  EXPECT_GT(n, 0.0);
  sc.spec.count *= 2;
  EXPECT_NEAR(estimated_steps(sc.spec), 2 * n, 1e-9 * n);  // linear in the count
  sc.spec.count = 1000000;
  sc.spec.time_limit = 10.0;
  expect_input_error([&] { check_run_length(sc.spec, false, "--allow-long"); }, {"--allow-long"});
  EXPECT_NO_THROW(check_run_length(sc.spec, true, "--allow-long"));
}

TEST(VtkOutput, LaneGridAndSeriesFiles) {
  EXPECT_TRUE(lane_offset(0, 0.1).isZero());
  EXPECT_TRUE(lane_offset(9, 0.1).isApprox(Vec3(0.1, 0.1, 0)));  // 8 columns
  EXPECT_TRUE(lane_offset(7, 2.0).isApprox(Vec3(14.0, 0, 0)));

  // One tetrahedron per lane, two lanes, the second lane ends after one snapshot.
  sim::BodyView b;
  b.id = 4;
  b.parent = 1;
  b.generation = 2;
  b.size = 1e-3;
  b.absorbed_specific_energy = 12.5;
  b.position = Vec3(0, 0, 1);
  b.local_shape.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  b.local_shape.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::vector<std::vector<sim::LaneSnapshot>> snaps(2);
  snaps[0] = {{0.0, {b}}, {1e-3, {b}}};
  snaps[1] = {{0.0, {b}}};
  const fs::path d = temp_dir("vtk");
  write_vtk_series(d, snaps, 5.0);
  const std::string series = read_text(d / "bodies.vtp.series");
  EXPECT_NE(series.find("\"file-series-version\""), std::string::npos);
  EXPECT_NE(series.find("\"time\": 0.001"), std::string::npos) << series;
  size_t vtp = 0;
  std::string first;
  for (const auto& e : fs::directory_iterator(d)) {
    if (e.path().extension() == ".vtp") {
      ++vtp;
      if (first.empty() || e.path().string() < first) first = e.path().string();
    }
  }
  EXPECT_EQ(vtp, 2u);  // one per snapshot time
  const std::string t0 = read_text(first);
  EXPECT_NE(t0.find("NumberOfPoints=\"8\""), std::string::npos) << t0.substr(0, 400);  // two lanes
  EXPECT_NE(t0.find("NumberOfPolys=\"8\""), std::string::npos);
  EXPECT_NE(t0.find("absorbed_energy_J_per_kg"), std::string::npos);
  EXPECT_NE(t0.find("12.5"), std::string::npos);
  EXPECT_NE(t0.find("\n5 0 1\n"), std::string::npos);  // lane 1's first vertex: offset (5, 0, 0) + position
  // No temporary files left.
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos);
  // A folder that does not exist: a failure of the environment (exit 3), not a crash.
  EXPECT_THROW(write_vtk_series(d / "missing", snaps, 5.0), EnvironmentError);
  fs::remove_all(d);
}

}  // namespace
}  // namespace breaksim::scene
