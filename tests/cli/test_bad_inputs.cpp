// The bad-input corpus (tests/cli/bad_inputs.tsv): every case runs the breaksim executable in a
// fresh folder holding the same fixtures, and must exit with its expected code, print one line
// on stderr containing its word, and leave the folder exactly as it was (nothing written,
// nothing removed, no staging folder). Controls (code 0) must succeed and leave no staging
// folder and the user's files intact.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

struct Case {
  int line = 0;
  int code = 0;
  std::string word, args, files;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<Case> read_corpus() {
  std::vector<Case> cases;
  std::ifstream in(BREAKSIM_CORPUS);
  std::string l;
  for (int n = 1; std::getline(in, l); ++n) {
    if (l.empty() || l[0] == '#') continue;
    std::vector<std::string> cols;
    for (size_t start = 0;;) {
      const size_t tab = l.find('\t', start);
      cols.push_back(l.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    if (cols.size() < 3) ADD_FAILURE() << "corpus line " << n << ": expected CODE<TAB>WORD<TAB>ARGS[<TAB>FILES]";
    if (cols.size() < 3) continue;
    Case c;
    c.line = n;
    c.code = std::stoi(cols[0]);
    c.word = cols[1];
    c.args = cols[2];
    if (cols.size() > 3) c.files = cols[3];
    cases.push_back(c);
  }
  return cases;
}

std::string unescape(const std::string& s) {
  std::string o;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size()) {
      const char n = s[++i];
      o += n == 'n' ? '\n' : n == 't' ? '\t' : n;
    } else {
      o += s[i];
    }
  }
  return o;
}

// COPPER{key=value}{key=value}: the copper ore preset with lines replaced (value "-" deletes
// the key; a key not in the file is added).
std::string derived_material(const std::string& spec) {
  std::string text = slurp(fs::path(BREAKSIM_ASSETS) / "materials" / "copper_ore.toml");
  std::vector<std::string> lines;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  size_t pos = spec.find('{');
  while (pos != std::string::npos) {
    const size_t end = spec.find('}', pos);
    const std::string kv = spec.substr(pos + 1, end - pos - 1);
    const size_t eq = kv.find('=');
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    bool found = false;
    for (std::string& l : lines) {
      if (l.rfind(key + " ", 0) == 0 || l.rfind(key + "=", 0) == 0) {
        l = value == "-" ? "" : key + " = " + value;
        found = true;
      }
    }
    if (!found) lines.push_back(key + " = " + value);
    pos = spec.find('{', end);
  }
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

void write_fixtures(const fs::path& dir) {
  auto put = [&](const std::string& name, const std::string& text) {
    fs::create_directories((dir / name).parent_path());
    std::ofstream(dir / name, std::ios::binary) << text;
  };
  const std::string tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  put("tet.obj", tet + "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  put("open.obj", tet + "f 1 3 2\nf 1 2 4\nf 1 4 3\n");
  put("inward.obj", tet + "f 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n");
  put("twisted.obj", tet + "f 1 3 2\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  put("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\nf 1 3 2\nf 2 3 4\n");
  put("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  put("badindex.obj", tet + "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 9\n");
  put("empty.obj", "");
  put("text.stl", "hello\n");
  put("mesh.xyz", tet);
  std::mt19937 rng(13);
  std::string garbage;
  for (int i = 0; i < 3000; ++i) garbage += static_cast<char>(rng() & 0xff);
  put("garbage.obj", garbage);
  put("garbage.ply", garbage);
  put("garbage.toml", garbage);
  // Found by the fuzzer (tests/fuzz): assimp looped for ever on this PLY header.
  put("hang.ply",
      "ply\nformat ascii 1.0\nelement vertex 4\nprpoerty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n"
      "3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  // Found by the fuzzer: assimp's Triangulate step aborted (SIGABRT) on this PLY body.
  put("abort.ply",
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
      "3 0 2 1\n3 0 1 3\n3oat x\nproperty float y\nproperty float z\nelement face 4\nproper 0 3 2\n3 1 2 3");
  put("user/notes.txt", "a file the user wrote\n");
  put("file.txt", "a regular file\n");
  put("copper.toml", derived_material("COPPER"));
  fs::create_directories(dir / "folder.toml");
  fs::create_directories(dir / "emptydir");
}

// Recursive listing: path -> size (folders -1), every entry, hidden ones included.
std::map<std::string, long long> listing(const fs::path& dir) {
  std::map<std::string, long long> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    m[rel] = e.is_directory() ? -1 : static_cast<long long>(e.file_size());
  }
  return m;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TEST(BadInputCorpus, HasAtLeast150Cases) {
  const std::vector<Case> cases = read_corpus();
  EXPECT_GE(std::count_if(cases.begin(), cases.end(), [](const Case& c) { return c.code != 0; }), 150);
}

// Four shards, so that CTest runs them in parallel.
constexpr int kShards = 4;
class BadInputCorpus : public ::testing::TestWithParam<int> {};

TEST_P(BadInputCorpus, EveryCaseExitsWithItsCodeAndLeavesNothing) {
  const std::vector<Case> all = read_corpus();
  std::vector<Case> cases;
  for (size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % kShards) == GetParam()) cases.push_back(all[i]);
  const fs::path root =
      fs::temp_directory_path() / ("breaksim_corpus_" + std::to_string(::getpid()) + "_" + std::to_string(GetParam()));
  fs::remove_all(root);
  int handled = 0;
  for (const Case& c : cases) {
    const fs::path dir = root / std::to_string(c.line);
    fs::create_directories(dir);
    write_fixtures(dir);
    // Extra files of the case: name=content, separated by "@@"; content "COPPER{k=v}..." derives
    // a material from the copper ore preset.
    std::string files = c.files;
    while (!files.empty()) {
      const size_t sep = files.find("@@");
      const std::string item = files.substr(0, sep);
      files = sep == std::string::npos ? "" : files.substr(sep + 2);
      const size_t eq = item.find('=');
      const std::string name = item.substr(0, eq), content = unescape(item.substr(eq + 1));
      fs::create_directories((dir / name).parent_path());
      std::ofstream(dir / name, std::ios::binary) << (content.rfind("COPPER", 0) == 0 ? derived_material(content) : content);
    }
    const auto before = listing(dir);
    const std::string cmd = "cd '" + dir.string() + "' && timeout 60 " + std::string(BREAKSIM_EXE) + " " + c.args +
                            " </dev/null >/dev/null 2>'" + (root / "stderr.txt").string() + "'";
    const int status = std::system(cmd.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    const std::string err = slurp(root / "stderr.txt");
    const auto after = listing(dir);
    const std::string where = "corpus line " + std::to_string(c.line) + ": breaksim " + c.args;
    bool ok = true;
    auto fail = [&](const std::string& what) {
      ADD_FAILURE() << where << ": " << what << "\n  stderr: " << err;
      ok = false;
    };
    if (code != c.code) fail("exit code " + std::to_string(code) + ", expected " + std::to_string(c.code));
    if (lower(err).find(lower(c.word)) == std::string::npos) fail("stderr lacks '" + c.word + "'");
    if (c.code != 0) {
      if (std::count(err.begin(), err.end(), '\n') != 1) fail("expected exactly one line on stderr");
      if (after != before) {
        std::string diff;
        for (const auto& [k, v] : after)
          if (!before.count(k) || before.at(k) != v) diff += " +" + k;
        for (const auto& [k, v] : before)
          if (!after.count(k)) diff += " -" + k;
        fail("the folder changed:" + diff);
      }
    } else {
      for (const auto& [k, v] : after)
        if (k.find(".tmp-") != std::string::npos || k.find(".old-") != std::string::npos) fail("left " + k);
      for (const auto& [k, v] : before)
        if (!after.count(k) && k.rfind("out", 0) != 0) fail("removed " + k);
    }
    handled += ok;
  }
  std::cout << "bad-input corpus, shard " << GetParam() << ": " << handled << " of " << cases.size()
            << " cases handled as promised\n";
  fs::remove_all(root);
}

INSTANTIATE_TEST_SUITE_P(Shards, BadInputCorpus, ::testing::Range(0, kShards));

}  // namespace
