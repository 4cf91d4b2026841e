#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "scene/mesh.hpp"

namespace breaksim::scene {
namespace {

std::string write_tmp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("breaksim_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

const char* kCube =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n"
    "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";

TEST(Mesh, BuiltInShapesAreConvexAndScaleToSieveSize) {
  for (const char* name : {"ore", "cube", "sphere"}) {
    const LoadedShape s = load_shape(name);
    EXPECT_EQ(s.warning, "") << name;
    EXPECT_EQ(check_convex_polyhedron(s.shape), "") << name;
    const ConvexPolyhedron p = scaled_to_sieve_size(s.shape, 5.47e-3);
    EXPECT_NEAR(sieve_size(p), 5.47e-3, 1e-12) << name;
    EXPECT_NEAR(mass_properties(p).centroid.norm(), 0.0, 1e-15) << name;
  }
}

TEST(Mesh, ObjCubeLoads) {
  const LoadedShape s = load_mesh(write_tmp("cube.obj", kCube));
  EXPECT_NEAR(mass_properties(s.shape).volume, 1.0, 1e-12);
  EXPECT_EQ(s.shape.vertices.size(), 8u);
}

TEST(Mesh, NonConvexBecomesHullWithWarning) {
  // A cube with one top corner pushed down into the body (a dent): two triangles replace the face.
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 0.5 0.5 0.5\n"
      "f 1 3 4 2\nf 1 2 6 5\nf 1 5 7 3\nf 5 6 8\nf 5 8 7\nf 3 7 8\nf 3 8 4\nf 2 4 8\nf 2 8 6\n";
  const LoadedShape s = load_mesh(write_tmp("dent.obj", text));
  EXPECT_NE(s.warning.find("not convex"), std::string::npos);
  EXPECT_EQ(check_convex_polyhedron(s.shape), "");
}

TEST(Mesh, BadMeshesAreRejected) {
  EXPECT_THROW(load_mesh("/nonexistent/mesh.obj"), InputError);
  std::string open = kCube;
  open = open.substr(0, open.rfind("f "));
  EXPECT_THROW(load_mesh(write_tmp("open.obj", open)), InputError);
  EXPECT_THROW(load_mesh(write_tmp("garbage.obj", "this is not a mesh\n")), InputError);
  EXPECT_THROW(load_mesh(write_tmp("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\nf 1 3 4 2\n")), InputError);
}

}  // namespace
}  // namespace breaksim::scene
