// End-to-end tests of the breaksim executable: output format and exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <unistd.h>
#include <cstdio>
#include <sstream>
#include <cmath>
#include <string>
#include <vector>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

namespace {

struct Result {
  int code;
  std::string out;
};

// Runs the executable with `args`; `env` (e.g. "PATH=/x") is set for it alone.
Result run(const std::string& args, const std::string& env = "") {
  const std::string cmd = (env.empty() ? "" : env + " ") + std::string(BREAKSIM_EXE) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

TEST(CliModel, CsvHeaderAndRows) {
  const Result r = run("model --material copper_ore --size 5.47mm --energies 100,445.3,900");
  ASSERT_EQ(r.code, 0);
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[0], "energy_J_per_kg,P0,E50b_J_per_kg,t10,t1.2,t1.5,t2,t4,t25,t50,t75");
  EXPECT_EQ(l[2].substr(0, 6), "445.3,");
}

TEST(CliModel, ProbabilitiesGiveEnergies) {
  const Result r = run("model --material limestone --probabilities 0.001,0.5,0.99");
  ASSERT_EQ(r.code, 0);
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 4u);
  // P0 column reproduces the requested probability.
  EXPECT_NEAR(std::stod(l[2].substr(l[2].find(',') + 1)), 0.5, 1e-9);
}

TEST(CliModel, JsonAndPsd) {
  const Result j = run("model --energies 445.3 --format json");
  ASSERT_EQ(j.code, 0);
  EXPECT_NE(j.out.find("\"Emax_J_per_kg\""), std::string::npos);
  EXPECT_NE(j.out.find("\"E50_J_per_kg\""), std::string::npos);
  const Result p = run("model --psd --energy 445.3J/kg --size 5.47mm");
  ASSERT_EQ(p.code, 0);
  const auto l = lines(p.out);
  EXPECT_EQ(l[0], "size_m,passing_percent");
  EXPECT_EQ(l.size(), 1u + 14u);  // sqrt(2) series from L to L/100
  EXPECT_EQ(l[1], "0.00547,100");
}

TEST(CliModel, BadInputExitsTwo) {
  EXPECT_EQ(run("model --material granite").code, 2);
  EXPECT_EQ(run("model --size 0").code, 2);
  EXPECT_EQ(run("model --size -1mm").code, 2);
  EXPECT_EQ(run("model --energies -5").code, 2);
  EXPECT_EQ(run("model --energies 5000").code, 2);  // >= Emax for copper ore at 5.47 mm
  EXPECT_EQ(run("model --energies 1,,2").code, 2);
  EXPECT_EQ(run("model --energies 1,x").code, 2);
  EXPECT_EQ(run("model --probabilities 0,0.5").code, 2);
  EXPECT_EQ(run("model --probabilities 1.5").code, 2);
  EXPECT_EQ(run("model --format xml").code, 2);
  EXPECT_EQ(run("model --bogus").code, 2);
  EXPECT_EQ(run("").code, 2);
}

// ---- breaksim fragment ----

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("breaksim_test_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  return d.string();
}

TEST(CliFragment, WritesEveryFileWithExactHeaders) {
  const std::string dir = temp_dir("fragment");
  const Result r = run("fragment --material copper_ore --size 5.47mm --energy 445.3 --seed 1 --out " + dir);
  ASSERT_EQ(r.code, 0);
  const auto frag = lines(read_text(dir + "/fragments.csv"));
  ASSERT_GT(frag.size(), 10u);
  EXPECT_EQ(frag[0], "id,volume_m3,mass_kg,sieve_size_m,cx_m,cy_m,cz_m,vertices");
  const auto psd = lines(read_text(dir + "/psd.csv"));
  EXPECT_EQ(psd[0], "size_m,target_passing_percent,passing_percent,resolved_passing_percent");
  // The fine grid: L 2^(-k/8) down to d_min (36 sizes), L/1.2, L/1.5, L/10 (L/2, L/4 are on it), d_min.
  EXPECT_EQ(psd.size(), 1u + 40u);
  EXPECT_EQ(psd[1].substr(0, 12), "0.00547,100,");
  const std::string obj = read_text(dir + "/fragments.obj");
  EXPECT_NE(obj.find("o fragment_0\n"), std::string::npos);
  const std::string json = read_text(dir + "/summary.json");
  for (const char* key : {"parent_mass_kg", "fragment_mass_kg", "fines_mass_kg", "n_fragments", "t10_target", "t10",
                          "max_psd_error_points", "seconds"}) {
    EXPECT_NE(json.find(std::string("\"") + key + "\""), std::string::npos) << key;
  }
  // Every fragmenter setting used, d_min from --d-min.
  for (const char* key : {"\"fragmenter\": {", "\"d_min_m\": 0.00025", "\"max_cells\": 4000", "\"learn_shape\": false",
                          "\"settings_file\": \"\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  // A settings file's [fragmenter] values reach the fragmenter and the summary: without plane
  // cuts the same seed cuts other fragments.
  const std::string settings = dir + "_settings.toml";
  std::ofstream(settings) << "[fragmenter]\ncap_pieces = 0\nfines_classes = 3\n";
  const std::string dir3 = temp_dir("fragment_settings");
  ASSERT_EQ(
      run("fragment --material copper_ore --size 5.47mm --energy 445.3 --seed 1 --settings " + settings + " --out " + dir3).code,
      0);
  const std::string json3 = read_text(dir3 + "/summary.json");
  for (const std::string& key :
       {std::string("\"cap_pieces\": 0"), std::string("\"fines_classes\": 3"), "\"settings_file\": \"" + settings + "\""}) {
    EXPECT_NE(json3.find(key), std::string::npos) << key;
  }
  EXPECT_NE(read_text(dir3 + "/fragments.csv"), read_text(dir + "/fragments.csv"));
  std::filesystem::remove_all(dir3);
  std::filesystem::remove(settings);
  // --t10 and a built-in mesh; the same seed gives the same fragments file.
  const std::string dir2 = temp_dir("fragment_t10");
  ASSERT_EQ(run("fragment --t10 5 --mesh cube --seed 2 --out " + dir2).code, 0);
  ASSERT_EQ(run("fragment --t10 5 --mesh cube --seed 2 --out " + dir).code, 0);
  EXPECT_EQ(read_text(dir + "/fragments.csv"), read_text(dir2 + "/fragments.csv"));
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(dir2);
}

TEST(CliFragment, BadInputExitsTwoAndLeavesNoFolder) {
  const std::string dir = temp_dir("fragment_bad");
  const std::string open_mesh = dir + "_open.obj", flat_mesh = dir + "_flat.obj";
  {
    std::ofstream o(open_mesh);  // a tetrahedron with one face missing
    o << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 1 2 3\n";
  }
  {
    std::ofstream o(flat_mesh);  // zero volume: two triangles on both sides of a square
    o << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\nf 1 3 2\nf 1 4 3\n";
  }
  const char* bad[] = {
      "--t10 0",
      "--t10 100",
      "--t10 -3",
      "--energy 0",
      "--energy 5000",
      "--energy 445 --t10 5",
      "",
      "--t10 5 --d-min 6mm",
      "--t10 5 --d-min 0",
      "--t10 5 --mesh /nonexistent.obj",
      "--t10 5 --material granite",
      "--t10 5 --impact 1,2",
      "--t10 5 --impact 1,0,0",
  };
  for (const char* args : bad) {
    EXPECT_EQ(run(std::string("fragment ") + args + " --out " + dir).code, 2) << args;
    EXPECT_FALSE(std::filesystem::exists(dir)) << args;
  }
  EXPECT_EQ(run("fragment --t10 5 --mesh " + open_mesh + " --out " + dir).code, 2);
  EXPECT_EQ(run("fragment --t10 5 --mesh " + flat_mesh + " --out " + dir).code, 2);
  EXPECT_EQ(run("fragment --t10 5").code, 2);  // --out is required
  EXPECT_FALSE(std::filesystem::exists(dir));
  std::filesystem::remove(open_mesh);
  std::filesystem::remove(flat_mesh);
}

TEST(CliFragment, StudyPrintsOneRowPerCase) {
  const Result r = run("fragment-study --materials limestone --probabilities 0.5 --extreme-t10 1 --seeds 1");
  ASSERT_EQ(r.code, 0);
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0].substr(0, 60), "material,P,energy_J_per_kg,t10_target,seeds,max_mean_error_p");
  EXPECT_EQ(run("fragment-study --seeds 0").code, 2);
}

// A --settings file sets the fit settings; an option on the command line overrides it. The row's
// columns up to the cost columns (timings) are compared.
TEST(CliFragment, StudySettingsFileUnderTheOptions) {
  const std::string settings =
      std::filesystem::temp_directory_path() / ("breaksim_test_cli_study_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(settings) << "[fragmenter]\ncap_pieces = 0\n";
  auto row = [](const std::string& args) {
    const Result r = run("fragment-study --materials copper_ore --probabilities 0.5 --extreme-t10 '' --seeds 2 " + args);
    EXPECT_EQ(r.code, 0) << args;
    const auto l = lines(r.out);
    if (l.size() != 2u) return std::string("no row");
    size_t k = 0;
    for (int commas = 0; commas < 16 && k != std::string::npos; ++commas) k = l[1].find(',', k + 1);
    return l[1].substr(0, k);  // material .. mean_fragments
  };
  const std::string defaults = row(""), no_caps = row("--cap-pieces 0");
  EXPECT_NE(defaults, no_caps);
  EXPECT_EQ(row("--settings " + settings), no_caps);
  EXPECT_EQ(row("--settings " + settings + " --cap-pieces 6"), defaults);
  std::filesystem::remove(settings);
}

// breaksim render-demo (renderer)
TEST(CliRenderDemo, WritesOneFrameAndRejectsBadInput) {
  const std::string dir = "/tmp/breaksim_test_cli_render_" + std::to_string(::getpid());
  const Result r = run("render-demo --out " + dir + " --fragments 12 --color-by energy --width 96 --height 64");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find(dir + "/frame_000001.png"), std::string::npos) << r.out;
  FILE* f = std::fopen((dir + "/frame_000001.png").c_str(), "rb");
  ASSERT_NE(f, nullptr);
  unsigned char sig[8] = {};
  EXPECT_EQ(std::fread(sig, 1, 8, f), 8u);
  std::fclose(f);
  EXPECT_EQ(sig[1], 'P');
  EXPECT_EQ(sig[2], 'N');
  EXPECT_EQ(sig[3], 'G');
  std::remove((dir + "/frame_000001.png").c_str());
  std::remove(dir.c_str());
  EXPECT_EQ(run("render-demo --out /proc/breaksim_frames").code, 2);
  EXPECT_EQ(run("render-demo --out " + dir + " --color-by rainbow").code, 2);
  EXPECT_EQ(run("render-demo --out " + dir + " --width 4").code, 2);
  EXPECT_EQ(run("render-demo").code, 2);
}

// ---- breaksim drop ----

std::string write_scene(const std::string& name, const std::string& text) {
  const auto p =
      std::filesystem::temp_directory_path() / ("breaksim_test_scene_" + name + "_" + std::to_string(::getpid()) + ".toml");
  std::ofstream(p) << text;
  return p.string();
}

TEST(CliDrop, SceneFileRunsAndWritesEveryOutput) {
  const std::string dir = temp_dir("drop"), vtk = temp_dir("drop_vtk");
  const std::string scene = write_scene("ok",
                                        "material = \"limestone\"\nsize = \"5.47 mm\"\nshape = \"cube\"\ncount = 3\n"
                                        "energy = \"60 J/kg\"\nseed = 4\nd_min = \"1 mm\"\ntime_limit = \"0.2 ms\"\n"
                                        "[camera]\nposition = [0.2, -0.15, 0.1]\ntarget = [0.0, 0.0, 0.0]\nfov_deg = 35\n"
                                        "[settings]\nrestitution = 0.4\n[fragmenter]\ncoarse_cells = 5\n");
  const Result r = run("drop --scene " + scene + " --out " + dir + " --vtk " + vtk + " --vtk-interval 0.05ms --threads 2");
  ASSERT_EQ(r.code, 0);
  const std::string json = read_text(dir + "/summary.json");
  for (const char* key : {"initial_mass_kg", "body_mass_kg", "fines_mass_kg", "mass_error_relative", "kinetic_energy_created_J",
                          "wall_seconds", "steps", "state_hash", "absorbed_specific_energy_J_per_kg", "fracture_energy_J_per_kg",
                          "t10_target", "t10_resolved", "fragments", "\"restitution\": 0.4", "\"fragmenter\": {",
                          "\"coarse_cells\": 5", "\"d_min_m\": 0.001", "\"fines_classes\": 8"}) {
    EXPECT_NE(json.find(std::string(key)), std::string::npos) << key;
  }
  EXPECT_EQ(lines(read_text(dir + "/events.csv"))[0].substr(0, 12), "lane,time_s,");
  EXPECT_EQ(lines(read_text(dir + "/psd.csv"))[0], "size_m,model_passing_percent,passing_percent,resolved_passing_percent");
  EXPECT_TRUE(std::filesystem::exists(vtk + "/bodies.vtp.series"));
  EXPECT_TRUE(std::filesystem::exists(vtk + "/bodies_000000.vtp"));
  EXPECT_NE(read_text(vtk + "/bodies_000001.vtp").find("Name=\"absorbed_energy_J_per_kg\""), std::string::npos);
  // Same seed, same result, whatever the thread count.
  const std::string dir1 = temp_dir("drop1");
  ASSERT_EQ(run("drop --scene " + scene + " --out " + dir1 + " --threads 1").code, 0);
  auto hash = [&](const std::string& d) {
    const std::string j = read_text(d + "/summary.json");
    const size_t k = j.find("\"state_hash\"");
    return j.substr(k, 40);
  };
  EXPECT_EQ(hash(dir), hash(dir1));
  for (const auto& d : {dir, vtk, dir1}) std::filesystem::remove_all(d);
}

TEST(CliDrop, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = temp_dir("drop_bad");
  const std::vector<std::string> bad = {
      "material = [",                                 // malformed TOML
      "colour = \"red\"",                             // unknown key
      "[settings]\nwobble = 1",                       // unknown settings key
      "size = \"5 kg\"",                              // wrong unit
      "energy = \"1e6 J/kg\"",                        // outside (0, Emax)
      "energy = \"100 J/kg\"\nvelocity = \"3 m/s\"",  // two impact definitions
      "shape = \"/nonexistent/mesh.obj\"",            // missing mesh
      "count = 0",
      "[settings]\nrestitution = 1.5",
      "[camera]\nposition = [0, 0, 1]",  // a camera position needs a target
      "[camera]\nfov_deg = 200",
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    const std::string scene = write_scene("bad" + std::to_string(i), bad[i]);
    EXPECT_EQ(run("drop --scene " + scene + " --out " + dir).code, 2) << bad[i];
    EXPECT_FALSE(std::filesystem::exists(dir)) << bad[i];
  }
  EXPECT_EQ(run("drop --scene /nonexistent.toml --out " + dir).code, 2);
  EXPECT_EQ(run("drop --energy -5 --out " + dir).code, 2);
  EXPECT_EQ(run("drop --out /proc/forbidden/x").code, 2);  // unwritable output, reported before running
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// ---- breaksim validate (reduced: CI-sized) ----

TEST(CliValidate, ReducedValidationHasTheStructureAndIsConsistentWithTheModel) {
  const std::string dir = temp_dir("validate");
  ASSERT_EQ(run("validate --materials copper_ore --particles 12 --energy-count 4 --threads 2 --out " + dir).code, 0);
  const auto j = read_text(dir + "/summary.json");
  for (const char* key :
       {"\"materials\"", "\"energies\"", "nominal_energy_J_per_kg", "\"particles\"", "\"broken\"", "fraction_broken", "ci95_low",
        "ci95_high", "model_P0_nominal", "model_P0_absorbed", "\"t10\"", "t10_resolved", "model_t10", "max_psd_error_points",
        "mass_error_relative", "wall_seconds", "\"threads\"", "\"settings\""}) {
    EXPECT_NE(j.find(key), std::string::npos) << key;
  }
  const auto rows = lines(read_text(dir + "/copper_ore.csv"));
  ASSERT_EQ(rows.size(), 5u);
  // Columns by name, from the header.
  std::map<std::string, size_t> col;
  {
    std::stringstream ss(rows[0]);
    for (std::string c; std::getline(ss, c, ',');) col[c] = col.size();
  }
  for (const char* c : {"fraction_broken", "model_P0_absorbed", "t10", "mass_error_relative", "broken", "steps"}) {
    ASSERT_TRUE(col.count(c)) << c << " missing from " << rows[0];
  }
  double last_t10 = 0;
  int broken_rows = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    std::vector<double> v;
    std::stringstream ss(rows[i]);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(std::stod(c));
    ASSERT_EQ(v.size(), col.size()) << rows[i];
    const double fraction = v[col["fraction_broken"]], model_abs = v[col["model_P0_absorbed"]], t10 = v[col["t10"]],
                 mass_error = v[col["mass_error_relative"]];
    EXPECT_LT(mass_error, 1e-12);
    EXPECT_GT(v[col["steps"]], 0) << rows[i];
    EXPECT_LT(std::abs(fraction - model_abs), 0.45) << rows[i];  // loose: 12 particles
    if (v[col["broken"]] > 0) {
      EXPECT_GT(t10, last_t10) << "t10 must grow with energy";
      last_t10 = t10;
      ++broken_rows;
    }
  }
  EXPECT_GE(broken_rows, 2);
  for (const char* png : {"copper_ore_probability.png", "copper_ore_t10.png", "copper_ore_psd.png"}) {
    const std::string data = read_text(dir + "/" + png);
    ASSERT_GT(data.size(), 1000u) << png;
    EXPECT_EQ(data.substr(1, 3), "PNG") << png;
  }
  EXPECT_EQ(run("validate --materials granite --out " + dir + "_x").code, 2);
  EXPECT_EQ(run("validate --particles 0 --out " + dir + "_x").code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir + "_x"));
  std::filesystem::remove_all(dir);
}

TEST(CliStudy, FollowupModeComparesEverySettingWithTheReference) {
  const std::string dir = temp_dir("study_followup");
  // Two runs of each setting: they must repeat exactly, and a setting's CPU time is their median.
  ASSERT_EQ(run("study --followup --materials copper_ore --particles 2 --after 0.1ms --repeats 2 --out " + dir).code, 0);
  const auto rows = lines(read_text(dir + "/study.csv"));
  ASSERT_GE(rows.size(), 4u);
  EXPECT_EQ(rows[0].substr(0, 64), "config,wall_seconds,cpu_seconds,broken_first_impact,steps,psd_ga");
  EXPECT_EQ(rows[1].substr(0, 29), "\"reference (step bound / 10)\"");
  EXPECT_EQ(rows[2].substr(0, 9), "\"default\"");
  const auto j = read_text(dir + "/study.json");
  for (const char* key :
       {"\"followup\"", "\"tolerances\"", "\"reference\"", "\"pareto_front\"", "default_on_pareto_front", "secondary_events",
        "rebreaks", "kinetic_energy_end_J", "energy_created_relative", "mass_error_relative", "\"repeats\": 2"}) {
    EXPECT_NE(j.find(key), std::string::npos) << key;
  }
  {
    const auto js = nlohmann::json::parse(j);
    const auto& runs = js["configs"][0]["cpu_seconds_runs"];
    ASSERT_EQ(runs.size(), 2u);
    EXPECT_NEAR(js["configs"][0]["cpu_seconds"].get<double>(), 0.5 * (runs[0].get<double>() + runs[1].get<double>()), 1e-12);
    // The front beyond the noise keeps every setting of the plain front (it needs more to
    // dominate), with the noise floor row's normalised error as the error noise.
    double floor_error = -1.0;
    for (const auto& c : js["configs"]) {
      if (c["noise_floor"].get<bool>()) floor_error = std::max(floor_error, c["normalised_error"].get<double>());
    }
    ASSERT_GE(floor_error, 0.0);
    EXPECT_EQ(js["pareto_error_noise"].get<double>(), floor_error);
    const auto& robust = js["pareto_front_beyond_noise"];
    for (const auto& name : js["pareto_front"]) {
      EXPECT_NE(std::find(robust.begin(), robust.end(), name), robust.end()) << name;
    }
    if (js["default_on_pareto_front"].get<bool>()) {
      EXPECT_TRUE(js["default_on_pareto_front_beyond_noise"].get<bool>());
    }
  }
  // The reference takes about ten times the steps of the default.
  auto steps = [&](const std::string& row) {
    std::vector<std::string> v;
    std::stringstream ss(row);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
    return std::stod(v[4]);
  };
  EXPECT_GT(steps(rows[1]), 5 * steps(rows[2]));
  EXPECT_EQ(run("study --followup --after 0ms --out " + dir + "_x").code, 2);
  EXPECT_EQ(run("study --followup --after 2kg --out " + dir + "_x").code, 2);
  EXPECT_EQ(run("study --followup --repeats 0 --out " + dir + "_x").code, 2);
  EXPECT_EQ(run("study --repeats 2 --out " + dir + "_x").code, 2);  // only with --followup
  EXPECT_FALSE(std::filesystem::exists(dir + "_x"));
  std::filesystem::remove_all(dir);
}

}  // namespace

namespace {
TEST(CliDrop, FramesAreWrittenAndAnUnwritableFramesFolderIsReportedFirst) {
  const std::string dir = temp_dir("drop_frames_out"), frames = temp_dir("drop_frames");
  const Result r = run("drop --count 2 --energy 100 --after 0.1ms --frames " + frames +
                       " --frame-interval 0.05ms --frame-width 160 --frame-height 90 --out " + dir);
  ASSERT_EQ(r.code, 0);
  EXPECT_TRUE(std::filesystem::exists(frames + "/frame_000001.png"));
  EXPECT_TRUE(std::filesystem::exists(frames + "/frame_000002.png"));
  EXPECT_EQ(read_text(frames + "/frame_000001.png").substr(1, 3), "PNG");
  std::filesystem::remove_all(dir);
  // Reported before the simulation starts: exit 2, no results folder.
  EXPECT_EQ(run("drop --count 2 --frames /proc/breaksim_frames --out " + dir).code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir));
  EXPECT_EQ(run("drop --count 2 --frames " + frames + " --color-by rainbow --out " + dir).code, 2);
  EXPECT_EQ(run("drop --count 2 --video x.mp4 --out " + dir).code, 2);  // --video needs --frames
  std::filesystem::remove_all(frames);
}

// The environment failing is exit 3, not bad input (docs/cli.md): a video without ffmpeg on the
// PATH, found before any work, nothing written.
TEST(CliDrop, MissingFfmpegIsAnEnvironmentFailure) {
  const std::string dir = temp_dir("drop_noffmpeg_out"), frames = temp_dir("drop_noffmpeg_frames");
  const std::string video = temp_dir("drop_noffmpeg") + ".mp4";
  const Result r = run("drop --count 1 --frames " + frames + " --video " + video + " --out " + dir, "PATH=/nonexistent");
  EXPECT_EQ(r.code, 3);
  EXPECT_FALSE(std::filesystem::exists(dir));
  EXPECT_FALSE(std::filesystem::exists(frames));
  EXPECT_FALSE(std::filesystem::exists(video));
}
}  // namespace

// ---- signals: a run stopped by SIGINT or SIGTERM leaves no staging folder ----

TEST(CliSignals, SigintAndSigtermRemoveTheStagingFolders) {
  namespace fs = std::filesystem;
  for (int sig : {SIGTERM, SIGINT}) {
    const fs::path dir = fs::temp_directory_path() / ("breaksim_sig_" + std::to_string(::getpid()) + "_" + std::to_string(sig));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setpgid(0, 0);
      const std::string out = (dir / "out").string(), vtk = (dir / "vtk").string();
      ::execl(BREAKSIM_EXE, BREAKSIM_EXE, "drop", "--count", "48", "--threads", "1", "--quiet", "--out", out.c_str(), "--vtk",
              vtk.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Wait until the staging folders exist (the run has started), then stop it.
    bool started = false;
    for (int k = 0; k < 200 && !started; ++k) {
      ::usleep(50000);
      for (const auto& e : fs::directory_iterator(dir))
        started = started || e.path().filename().string().find(".tmp-") != std::string::npos;
    }
    ASSERT_TRUE(started);
    ::usleep(300000);
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
    EXPECT_TRUE(fs::is_empty(dir)) << "signal " << sig << ": " << fs::directory_iterator(dir)->path();
    fs::remove_all(dir);
  }
}

// ---- --force: the only way to replace a folder breaksim did not write ----

TEST(CliOutputs, ForeignFolderIsRefusedUnlessForce) {
  namespace fs = std::filesystem;
  const fs::path dir = temp_dir("force");
  fs::create_directories(dir);
  std::ofstream(dir / "notes.txt") << "mine";
  EXPECT_EQ(run("fragment --t10 3 --out " + dir.string()).code, 2);
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  ASSERT_EQ(run("fragment --t10 3 --force --out " + dir.string()).code, 0);
  EXPECT_FALSE(fs::exists(dir / "notes.txt"));
  EXPECT_TRUE(fs::exists(dir / "fragments.csv"));
  EXPECT_TRUE(fs::exists(dir / ".breaksim-output"));
  // A second run replaces its own earlier output without --force.
  EXPECT_EQ(run("fragment --t10 3 --seed 2 --out " + dir.string() + "/").code, 0);
  for (const auto& e : fs::directory_iterator(dir.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(".breaksim_test_cli_force"), std::string::npos) << e.path();
  }
  fs::remove_all(dir);
}
