// End-to-end tests of the breaksim executable: output format and exit codes.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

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

}  // namespace
