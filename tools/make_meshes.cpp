// Writes the built-in particle shapes to assets/meshes/ (run once; the OBJ files are committed):
//   ore.obj    irregular angular ore-like convex particle (like Fig. 2 of the reference paper)
//   cube.obj   unit cube
//   sphere.obj near-sphere (convex hull of 42 points of a once-subdivided icosahedron)
// Every shape is scaled to sieve size 1 (a scene scales it to the particle size L).
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

#include "core/geometry.hpp"
#include "sim/convex_hull.hpp"

using namespace breaksim;

static void write_obj(const std::string& path, const ConvexPolyhedron& p0, const std::string& comment) {
  const MassProperties mp = mass_properties(p0);
  ConvexPolyhedron p = p0;
  for (Vec3& v : p.vertices) v -= mp.centroid;
  p = scaled(p, 1.0 / sieve_size(p));
  std::ofstream out(path);
  out << "# " << comment << "\n# sieve size 1 (scaled by the scene to the particle size)\n";
  out.precision(17);
  for (const Vec3& v : p.vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& f : p.faces) {
    out << "f";
    for (int i : f) out << " " << i + 1;
    out << "\n";
  }
  std::cout << path << ": " << p.vertices.size() << " vertices, " << p.faces.size() << " faces, check '"
            << check_convex_polyhedron(p) << "'\n";
}

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "assets/meshes";
  // Ore: 26 points at random directions on an ellipsoid 1 : 0.78 : 0.62, radii perturbed +-12 %.
  std::mt19937_64 rng(20181008);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0.88, 1.12);
  std::vector<Vec3> pts;
  for (int i = 0; i < 26; ++i) {
    const Vec3 d = Vec3(n(rng), n(rng), n(rng)).normalized();
    pts.push_back(u(rng) * Vec3(1.0 * d.x(), 0.78 * d.y(), 0.62 * d.z()));
  }
  write_obj(dir + "/ore.obj", sim::convex_hull(pts),
            "breaksim generic ore-like particle: hull of 26 perturbed ellipsoid points, seed 20181008");
  write_obj(dir + "/cube.obj", make_box(Vec3(0.5, 0.5, 0.5)), "breaksim cube");
  // Near-sphere: icosahedron vertices subdivided twice, projected to the unit sphere.
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& x : v) x.normalize();
  for (int level = 0; level < 1; ++level) {
    const ConvexPolyhedron h = sim::convex_hull(v);
    std::vector<Vec3> w = h.vertices;
    for (const auto& f : h.faces) {
      for (size_t k = 0; k < f.size(); ++k) w.push_back((h.vertices[f[k]] + h.vertices[f[(k + 1) % f.size()]]).normalized());
    }
    v = w;
  }
  write_obj(dir + "/sphere.obj", sim::convex_hull(v), "breaksim near-sphere: hull of a once-subdivided icosahedron");
  return 0;
}
