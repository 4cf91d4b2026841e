#pragma once
/// \file Particle shapes from mesh files (assimp: OBJ, STL, PLY, ...).
#include <cstdint>
#include <string>

#include "core/geometry.hpp"

namespace breaksim::scene {

/// Largest mesh file read (unit: bytes): a 200k-vertex OBJ is about 20 MB.
inline constexpr std::uintmax_t kMaxMeshBytes = 256ull << 20;

/// A loaded particle shape.
struct LoadedShape {
  ConvexPolyhedron shape;  ///< convex, centred on its centroid, in the file's units
  std::string warning;     ///< non-empty if the mesh was not convex and its hull was taken
};

/// Loads a closed mesh and returns its convex hull centred on the centroid. A non-convex mesh
/// is replaced by its hull (with a warning). Throws InputError naming the file and the reason
/// for a missing file, a folder or device, a format other than OBJ/STL/PLY, an empty or too
/// large file (kMaxMeshBytes), one assimp cannot read, an open or inconsistently oriented
/// surface, a non-finite vertex, or zero volume.
LoadedShape load_mesh(const std::string& path);

/// Resolves a shape name: "ore", "cube", "sphere" (built-in meshes under assets/meshes/) or a
/// path to a mesh file.
LoadedShape load_shape(const std::string& name_or_path);

}  // namespace breaksim::scene
