#include "scene/mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <map>

#include "core/error.hpp"
#include "scene/materials.hpp"
#include "sim/convex_hull.hpp"

namespace breaksim::scene {

namespace {

// Assimp 5.2's PLY reader loops for ever on a header it cannot parse (found by the fuzzer:
// a misspelt "property" line), so the header is checked here first: "ply", then known keywords
// only, then "end_header" within the first 64 kB.
void check_ply_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  size_t read = 0;
  bool first = true;
  while (std::getline(in, line)) {
    read += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string word = line.substr(0, line.find(' '));
    if (first) {
      if (line != "ply") throw InputError(path + ": not a PLY file (the first line is not 'ply')");
      first = false;
    } else if (word == "end_header") {
      return;
    } else if (word != "format" && word != "comment" && word != "obj_info" && word != "element" && word != "property") {
      throw InputError(path + ": malformed PLY header (unknown line '" + line.substr(0, 40) + "')");
    }
    if (read > (64u << 10)) break;
  }
  throw InputError(path + ": malformed PLY header (no end_header in the first 64 kB)");
}

}  // namespace

LoadedShape load_mesh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputError(path + ": mesh file not found");
  if (fs::is_directory(st)) throw InputError(path + ": is a folder, not a mesh file");
  if (!fs::is_regular_file(st)) throw InputError(path + ": not a regular file (a device or pipe)");
  std::string ext = fs::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != ".obj" && ext != ".stl" && ext != ".ply") {
    throw InputError(path + ": unsupported mesh format '" + ext + "' (give an .obj, .stl or .ply file)");
  }
  const auto bytes = fs::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read (" + ec.message() + ")");
  if (bytes == 0) throw InputError(path + ": the mesh file is empty");
  if (bytes > kMaxMeshBytes) {
    throw InputError(path + ": mesh file too large (" + std::to_string(bytes) + " bytes; the limit is " +
                     std::to_string(kMaxMeshBytes) + ")");
  }
  if (::access(path.c_str(), R_OK) != 0) throw InputError(path + ": cannot read (" + std::strerror(errno) + ")");
  if (ext == ".ply") check_ply_header(path);
  Assimp::Importer importer;
  // No assimp post-processing: its Triangulate step aborts the process (ai_assert) on some
  // malformed PLY files (found by the fuzzer); polygons are used as they are and equal vertices
  // are merged below.
  const aiScene* sc = importer.ReadFile(path, 0);
  if (!sc || !sc->mRootNode || sc->mNumMeshes == 0) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "no faces found: not a valid " + ext.substr(1) + " mesh";
    throw InputError(path + ": cannot read the mesh (" + why + ")");
  }
  ConvexPolyhedron surface;
  for (unsigned m = 0; m < sc->mNumMeshes; ++m) {
    const aiMesh* mesh = sc->mMeshes[m];
    const int base = static_cast<int>(surface.vertices.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      surface.vertices.emplace_back(mesh->mVertices[i].x, mesh->mVertices[i].y, mesh->mVertices[i].z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices < 3) continue;  // points and lines carry no surface
      std::vector<int> loop;
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh->mNumVertices) throw InputError(path + ": a face refers to a vertex that does not exist");
        loop.push_back(base + static_cast<int>(face.mIndices[k]));
      }
      surface.faces.push_back(std::move(loop));
    }
  }
  if (surface.faces.size() < 4) throw InputError(path + ": mesh has fewer than 4 faces");
  for (const Vec3& v : surface.vertices) {
    if (!v.allFinite()) throw InputError(path + ": a vertex coordinate is not finite");
  }
  // STL stores unshared vertices: merge equal positions so that edges can be matched.
  std::map<std::tuple<double, double, double>, int> index;
  std::vector<int> remap(surface.vertices.size());
  std::vector<Vec3> unique;
  for (size_t i = 0; i < surface.vertices.size(); ++i) {
    const Vec3& v = surface.vertices[i];
    auto [it, inserted] = index.try_emplace({v.x(), v.y(), v.z()}, static_cast<int>(unique.size()));
    if (inserted) unique.push_back(v);
    remap[i] = it->second;
  }
  for (auto& f : surface.faces)
    for (int& i : f) i = remap[i];
  surface.vertices = unique;

  const std::string why = check_convex_polyhedron(surface, 1e-6);
  if (why.find("open") != std::string::npos || why.find("orient") != std::string::npos ||
      why.find("index") != std::string::npos || why.find("repeats") != std::string::npos) {
    throw InputError(path + ": mesh is not a closed surface (" + why + ")");
  }
  if (why.find("volume") != std::string::npos) throw InputError(path + ": mesh has zero volume (or its faces point inwards)");
  LoadedShape out;
  if (!why.empty()) out.warning = path + ": mesh is not convex; using its convex hull";
  out.shape = sim::convex_hull(surface.vertices);
  const Vec3 c = mass_properties(out.shape).centroid;
  for (Vec3& v : out.shape.vertices) v -= c;
  return out;
}

LoadedShape load_shape(const std::string& name) {
  if (name == "ore" || name == "cube" || name == "sphere") {
    return load_mesh((std::filesystem::path(assets_dir()) / "meshes" / (name + ".obj")).string());
  }
  return load_mesh(name);
}

}  // namespace breaksim::scene
