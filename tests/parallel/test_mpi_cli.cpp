// `mpirun -n 2 breaksim ...` against the single-process run: the same outputs (timing fields
// aside), bad input reported once with exit code 2 and no output, a failing or killed rank ends
// the run without output. Skipped (with the reason) where the build has no MPI or no mpirun.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string temp_path(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("breaksim_test_mpi_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

// Runs `prefix breaksim args`; stderr is kept apart from stdout.
Result run(const std::string& prefix, const std::string& args) {
  const std::string err = temp_path("stderr");
  const std::string cmd = prefix + std::string(BREAKSIM_EXE) + " " + args + " 2>" + err;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  Result r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, read_text(err)};
  fs::remove(err);
  return r;
}

// -q: without it, mpirun adds its own notice when rank 0 exits with a non-zero code.
std::string mpirun(int ranks) {
  std::string s = std::string(BREAKSIM_MPIEXEC) + " -q -n " + std::to_string(ranks) + " --oversubscribe ";
  if (::geteuid() == 0) s += "--allow-run-as-root ";
  return s;
}

#define SKIP_WITHOUT_MPI()                                                        \
  if (!BREAKSIM_WITH_MPI)                                                         \
  GTEST_SKIP() << "built without MPI (BREAKSIM_MPI=OFF or Open MPI not found at " \
                  "configure time): the mpirun tests do not apply"

// Timing fields (wall and CPU seconds, thread counts) differ between runs; everything else must not.
void strip_timing(nlohmann::json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (it.key().find("seconds") != std::string::npos || it.key() == "threads") {
        it = j.erase(it);
      } else {
        strip_timing(it.value());
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) strip_timing(v);
  }
}

std::string csv_without_timing(const std::string& text) {
  std::istringstream in(text);
  std::vector<bool> keep;
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (keep.empty())
      for (const std::string& c : cells) keep.push_back(c.find("seconds") == std::string::npos);
    for (size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

// Every file of `a` is in `b` with the same content (JSON and CSV minus timing fields, other
// files byte for byte), and `b` has no other file. Returns the number of files compared.
int expect_same_outputs(const std::string& a, const std::string& b) {
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    const std::string x = read_text(e.path().string()), y = read_text((fs::path(b) / rel).string());
    ++files;
    if (rel.extension() == ".json") {
      nlohmann::json jx = nlohmann::json::parse(x), jy = nlohmann::json::parse(y);
      strip_timing(jx);
      strip_timing(jy);
      EXPECT_EQ(jx, jy) << rel;
    } else if (rel.extension() == ".csv") {
      EXPECT_EQ(csv_without_timing(x), csv_without_timing(y)) << rel;
    } else {
      EXPECT_TRUE(x == y) << rel << " differs";
    }
  }
  int other = 0;
  for (const auto& e : fs::recursive_directory_iterator(b)) other += e.is_regular_file();
  EXPECT_EQ(files, other);
  return files;
}

std::string write_scene(const std::string& name, const std::string& text) {
  const std::string p = temp_path("scene_" + name) + ".toml";
  std::ofstream(p) << text;
  return p;
}

const char* kScene =
    "material = \"copper_ore\"\nsize = \"5.47 mm\"\nshape = \"cube\"\ncount = 4\nprobability = 0.9\nseed = 3\n"
    "d_min = \"1 mm\"\ntime_limit = \"0.3 ms\"\n";

TEST(MpiCli, ReducedValidationOnTwoRanksGivesTheSingleProcessOutputs) {
  SKIP_WITHOUT_MPI();
  const std::string one = temp_path("validate1"), two = temp_path("validate2");
  const std::string args = "validate --materials copper_ore --particles 6 --energy-count 4 --out ";
  ASSERT_EQ(run("", args + one + " --threads 2").code, 0);
  const Result r = run(mpirun(2), args + two + " --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GE(expect_same_outputs(one, two), 5);  // summary.json, copper_ore.csv, three plots
  const auto j = nlohmann::json::parse(read_text(two + "/summary.json"));
  EXPECT_TRUE(j.contains("materials"));
  fs::remove_all(one);
  fs::remove_all(two);
}

TEST(MpiCli, SmallDropOnTwoRanksGivesTheSingleProcessOutputsAndStateHash) {
  SKIP_WITHOUT_MPI();
  const std::string scene = write_scene("drop", kScene);
  const std::string one = temp_path("drop1"), two = temp_path("drop2");
  const std::string args = "drop --quiet --scene " + scene + " --vtk-interval 0.1ms ";
  const Result r1 = run("", args + "--out " + one + " --vtk " + one + "_vtk --threads 1");
  ASSERT_EQ(r1.code, 0) << r1.err;
  // Every lane on rank 1 (BREAKSIM_MPI_ROOT_LANES=0), so every output and snapshot crosses
  // between the ranks; BREAKSIM_MPI_STATS: rank 0 reports how many lanes each rank ran.
  const Result r = run("BREAKSIM_MPI_ROOT_LANES=0 BREAKSIM_MPI_STATS=1 " + mpirun(2),
                       args + "--out " + two + " --vtk " + two + "_vtk --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(expect_same_outputs(one, two), 4);                    // summary.json, events.csv, psd.csv, the output marker
  EXPECT_GE(expect_same_outputs(one + "_vtk", two + "_vtk"), 4);  // the series and its frames
  auto state_hash = [](const std::string& dir) {
    const std::string j = read_text(dir + "/summary.json");
    const size_t k = j.find("\"state_hash\"");
    return k == std::string::npos ? std::string() : j.substr(k, 34);
  };
  EXPECT_FALSE(state_hash(one).empty());
  EXPECT_EQ(state_hash(one), state_hash(two));
  const size_t k = r.err.find("breaksim-mpi-stats ");
  ASSERT_NE(k, std::string::npos) << r.err;
  const auto stats = nlohmann::json::parse(r.err.substr(k + 19, r.err.find('\n', k) - k - 19));
  EXPECT_EQ(stats.at("ranks"), 2);
  EXPECT_EQ(stats.at("lanes"), 4);
  EXPECT_EQ(stats.at("lanes_per_rank"), nlohmann::json::array({0, 4}));
  for (const auto& d : {one, two, one + "_vtk", two + "_vtk"}) fs::remove_all(d);
  fs::remove(scene);
}

// Lines on stderr: one from breaksim (rank 0), none from the other rank or from mpirun.
int breaksim_lines(const std::string& err) {
  int n = 0;
  for (char c : err) n += c == '\n';
  EXPECT_EQ(err.rfind("breaksim: ", 0), 0u) << err;
  return n;
}

TEST(MpiCli, BadSceneAndBadOptionsAreReportedOnceWithExitTwoAndNoOutput) {
  SKIP_WITHOUT_MPI();
  const std::string scene = write_scene("bad", "material = \"copper_ore\"\nwobble = 1\n");
  const std::string out = temp_path("bad");
  const Result r = run(mpirun(2), "drop --scene " + scene + " --out " + out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(breaksim_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("wobble"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const Result o = run(mpirun(2), "validate --particles 0 --out " + out);
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(breaksim_lines(o.err), 1) << o.err;
  const Result h = run(mpirun(2), "drop --help");
  EXPECT_EQ(h.code, 0);
  size_t usage = 0;
  for (size_t k = h.out.find("--scene"); k != std::string::npos; k = h.out.find("--scene", k + 1)) ++usage;
  EXPECT_EQ(usage, 1u) << h.out;  // printed by rank 0 only
  EXPECT_FALSE(fs::exists(out));
  fs::remove(scene);
}

TEST(MpiCli, AFailingOrKilledRankEndsTheRunWithoutOutput) {
  SKIP_WITHOUT_MPI();
  const std::string scene = write_scene("fault", kScene);
  const std::string out = temp_path("fault");
  // An exception in a lane on rank 1: one message naming the lane and the rank, exit 1 (internal).
  // BREAKSIM_MPI_ROOT_LANES=0: every lane goes to rank 1, which fails at its first.
  const Result t = run("BREAKSIM_MPI_ROOT_LANES=0 BREAKSIM_MPI_FAULT=throw " + mpirun(2),
                       "drop --quiet --threads 1 --scene " + scene + " --out " + out);
  EXPECT_EQ(t.code, 1) << t.err;
  EXPECT_EQ(breaksim_lines(t.err), 1) << t.err;
  EXPECT_NE(t.err.find("(rank 1): injected fault"), std::string::npos) << t.err;
  EXPECT_FALSE(fs::exists(out));
  // Rank 1 killed by SIGKILL at its first lane: mpirun ends rank 0, which removes its staging folder.
  const Result k = run("BREAKSIM_MPI_ROOT_LANES=0 BREAKSIM_MPI_FAULT=kill " + mpirun(2),
                       "drop --quiet --threads 1 --scene " + scene + " --out " + out);
  EXPECT_NE(k.code, 0) << k.err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().find(fs::path(out).filename().string()), std::string::npos) << e.path();
  fs::remove(scene);
}

}  // namespace
