// libFuzzer targets for the input readers: scene and material TOML files and mesh files.
// Built with clang (-fsanitize=fuzzer,address,undefined) by scripts/fuzz.sh, not by CMake.
// The property: any input either loads or raises InputError; anything else (a crash, a
// sanitizer report, another exception type) is a finding.
//   FUZZ_TARGET=toml: the bytes are a scene file (and, separately, a material file and the
//                     `fragment` command's [fragmenter] settings file)
//   FUZZ_TARGET=mesh: byte 0 picks the format (obj, stl, ply), the rest is the file
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "scene/drop_scene.hpp"
#include "scene/fragment_job.hpp"
#include "scene/materials.hpp"
#include "scene/mesh.hpp"

namespace {

std::string temp_file(const std::string& ext) { return "/tmp/breaksim_fuzz_" + std::to_string(::getpid()) + ext; }

void write(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string target = std::getenv("FUZZ_TARGET") ? std::getenv("FUZZ_TARGET") : "toml";
  if (target == "toml") {
    try {
      breaksim::scene::parse_material(std::string(reinterpret_cast<const char*>(data), size), "fuzz.toml");
    } catch (const breaksim::InputError&) {
    }
    const std::string path = temp_file(".toml");
    write(path, data, size);
    try {
      breaksim::scene::load_drop_scene(path);
    } catch (const breaksim::InputError&) {
    }
    try {
      breaksim::scene::load_fragmenter_settings(path);
    } catch (const breaksim::InputError&) {
    }
    std::remove(path.c_str());
  } else {
    if (size < 1) return 0;
    static const char* kExt[] = {".obj", ".stl", ".ply"};
    const std::string path = temp_file(kExt[data[0] % 3]);
    write(path, data + 1, size - 1);
    try {
      breaksim::scene::load_mesh(path);
    } catch (const breaksim::InputError&) {
    }
    std::remove(path.c_str());
  }
  return 0;
}
