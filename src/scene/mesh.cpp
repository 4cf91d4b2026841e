#include "scene/mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <map>

#include "core/error.hpp"
#include "scene/materials.hpp"
#include "sim/convex_hull.hpp"

namespace breaksim::scene {

LoadedShape load_mesh(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": mesh file not found");
  Assimp::Importer importer;
  const aiScene* sc = importer.ReadFile(path, aiProcess_JoinIdenticalVertices | aiProcess_Triangulate);
  if (!sc || !sc->mRootNode || sc->mNumMeshes == 0) {
    throw InputError(path + ": cannot read mesh (" + std::string(importer.GetErrorString()) + ")");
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
      for (unsigned k = 0; k < face.mNumIndices; ++k) loop.push_back(base + static_cast<int>(face.mIndices[k]));
      surface.faces.push_back(std::move(loop));
    }
  }
  if (surface.faces.size() < 4) throw InputError(path + ": mesh has fewer than 4 faces");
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
  for (auto& f : surface.faces) for (int& i : f) i = remap[i];
  surface.vertices = unique;

  const std::string why = check_convex_polyhedron(surface, 1e-6);
  if (why.find("open") != std::string::npos || why.find("orient") != std::string::npos) {
    throw InputError(path + ": mesh is not a closed surface (" + why + ")");
  }
  if (why.find("volume") != std::string::npos) throw InputError(path + ": mesh has zero volume");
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
