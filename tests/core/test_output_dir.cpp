// Output safety: markers, --force, normalised paths, distinct outputs, stale staging folders.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/output_dir.hpp"

namespace breaksim {
namespace {
namespace fs = std::filesystem;

class OutputDirTest : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("breaksim_outdir_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void put(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  fs::path dir_;
};

TEST_F(OutputDirTest, CommitWritesAMarkerListingTheFilesAndReplacesOnlyItsOwnKind) {
  const fs::path t = dir_ / "out";
  {
    StagedDir s(t, "drop");
    put(s.file("a.csv"), "1\n");
    s.commit();
  }
  EXPECT_TRUE(fs::exists(t / "a.csv"));
  EXPECT_TRUE(is_replaceable_output(t, "drop"));
  EXPECT_FALSE(is_replaceable_output(t, "validate"));
  EXPECT_THROW(StagedDir(t, "validate"), InputError);
  {
    StagedDir s(t, "drop");  // an earlier output of the same kind is replaced
    put(s.file("b.csv"), "2\n");
    s.commit();
  }
  EXPECT_FALSE(fs::exists(t / "a.csv"));
  EXPECT_TRUE(fs::exists(t / "b.csv"));
  // A file the user added makes it not ours any more.
  put(t / "notes.txt", "mine");
  try {
    StagedDir s(t, "drop");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("notes.txt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(t / "notes.txt"));
  {
    StagedDir s(t, "drop", /*force=*/true);
    s.commit();
  }
  EXPECT_FALSE(fs::exists(t / "notes.txt"));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().filename(), "out");  // nothing hidden left
}

TEST_F(OutputDirTest, AFolderBreaksimDidNotWriteIsRefusedAndKept) {
  put(dir_ / "user" / "data.txt", "precious");
  EXPECT_THROW(StagedDir(dir_ / "user", "drop"), InputError);
  EXPECT_THROW(StagedDir(dir_ / "user" / "data.txt", "drop"), InputError);  // a file
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
  fs::create_directories(dir_ / "empty");
  StagedDir s(dir_ / "empty", "drop");  // an empty folder holds nothing to lose
  s.commit();
}

TEST_F(OutputDirTest, TrailingSlashAndDotsAreNormalised) {
  const fs::path t = dir_ / "out";
  {
    StagedDir s(t.string() + "/", "drop");
    EXPECT_EQ(s.target(), t);
    s.commit();
  }
  EXPECT_TRUE(fs::is_directory(t));
  StagedDir s2((dir_ / "x" / ".." / "out" / ".").string(), "drop");
  EXPECT_EQ(s2.target(), t);
  EXPECT_THROW(normalise_output_path("/", "--out"), InputError);
  EXPECT_THROW(normalise_output_path(".", "--out"), InputError);
  EXPECT_THROW(normalise_output_path("..", "--out"), InputError);
  EXPECT_THROW(normalise_output_path("", "--out"), InputError);
}

TEST_F(OutputDirTest, OutputsMayNeitherCoincideNorNest) {
  const fs::path a = dir_ / "a";
  EXPECT_THROW(check_distinct_outputs({{"--out", a}, {"--vtk", a.string() + "/"}}), InputError);
  EXPECT_THROW(check_distinct_outputs({{"--out", a}, {"--vtk", a / "vtk"}}), InputError);
  EXPECT_THROW(check_distinct_outputs({{"--out", a / "x" / ".."}, {"--frames", a}}), InputError);
  fs::create_directories(dir_ / "real");
  fs::create_symlink(dir_ / "real", dir_ / "link");
  EXPECT_THROW(check_distinct_outputs({{"--out", dir_ / "link"}, {"--vtk", dir_ / "real"}}), InputError);
  EXPECT_NO_THROW(check_distinct_outputs({{"--out", a}, {"--vtk", dir_ / "ab"}, {"--video", dir_ / "a.mp4"}}));
}

TEST_F(OutputDirTest, FailedRunLeavesNothingIncludingTheParentsItCreated) {
  {
    StagedDir s(dir_ / "p" / "q" / "out", "drop");
    put(s.file("half.csv"), "1\n");
  }  // no commit
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(OutputDirTest, StaleStagingOfADeadProcessIsRemovedALiveOneKept) {
  // A PID that is surely dead: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int st = 0;
  ::waitpid(child, &st, 0);
  const fs::path stale = dir_ / (".out.tmp-" + std::to_string(child));
  put(stale / kOutputMarker, "breaksim output\nkind = drop\nfiles:\n");
  const fs::path foreign = dir_ / (".out.tmp-" + std::to_string(child + 1000000));  // no marker: not ours
  fs::create_directories(foreign);
  const fs::path live = dir_ / (".out.tmp-" + std::to_string(::getppid()));
  put(live / kOutputMarker, "breaksim output\nkind = drop\nfiles:\n");
  StagedDir s(dir_ / "out", "drop");
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(foreign));
  EXPECT_TRUE(fs::exists(live));
}

TEST(SafeFileName, NeverAPath) {
  EXPECT_EQ(safe_file_name("copper_ore"), "copper_ore");
  EXPECT_EQ(safe_file_name("../../x"), "_._.._x");
  EXPECT_EQ(safe_file_name(".."), "_.");
  EXPECT_EQ(safe_file_name(""), "_");
  EXPECT_EQ(safe_file_name("a b/c"), "a_b_c");
  EXPECT_EQ(safe_file_name(std::string(300, 'a')).size(), 100u);
}

TEST(ReadFileBounded, RefusesFoldersDevicesAndLargeFiles) {
  EXPECT_THROW(read_file_bounded("/tmp", 100), InputError);
  EXPECT_THROW(read_file_bounded("/dev/zero", 100), InputError);
  EXPECT_THROW(read_file_bounded("/nonexistent/file", 100), InputError);
  const fs::path p = fs::temp_directory_path() / ("breaksim_bounded_" + std::to_string(::getpid()));
  std::ofstream(p) << std::string(200, 'x');
  EXPECT_THROW(read_file_bounded(p, 100), InputError);
  EXPECT_EQ(read_file_bounded(p, 200).size(), 200u);
  fs::remove(p);
}

}  // namespace
}  // namespace breaksim
