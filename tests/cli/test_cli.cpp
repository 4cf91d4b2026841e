// End-to-end tests of the breaksim executable: output format and exit codes.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <cstdio>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace {

struct Result {
  int code;
  std::string out;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(BREAKSIM_EXE) + " " + args + " 2>/dev/null";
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
  EXPECT_EQ(psd.size(), 1u + 10u);  // L down to d_min: 9 sieves of the sqrt(2) series, then d_min
  EXPECT_EQ(psd[1].substr(0, 12), "0.00547,100,");
  const std::string obj = read_text(dir + "/fragments.obj");
  EXPECT_NE(obj.find("o fragment_0\n"), std::string::npos);
  const std::string json = read_text(dir + "/summary.json");
  for (const char* key : {"parent_mass_kg", "fragment_mass_kg", "fines_mass_kg", "n_fragments", "t10_target", "t10",
                          "max_psd_error_points", "seconds"}) {
    EXPECT_NE(json.find("\"" + std::string(key) + "\""), std::string::npos) << key;
  }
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
      "--t10 0", "--t10 100", "--t10 -3", "--energy 0", "--energy 5000", "--energy 445 --t10 5", "",
      "--t10 5 --d-min 6mm", "--t10 5 --d-min 0", "--t10 5 --mesh /nonexistent.obj", "--t10 5 --material granite",
      "--t10 5 --impact 1,2", "--t10 5 --impact 1,0,0",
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
  EXPECT_EQ(l[0].substr(0, 40), "material,P,energy_J_per_kg,t10_target,me");
  EXPECT_EQ(run("fragment-study --seeds 0").code, 2);
}

}  // namespace
