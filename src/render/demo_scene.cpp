#include "render/demo_scene.hpp"

#include <cmath>
#include <map>
#include <random>

#include <Eigen/Geometry>

#include "core/error.hpp"

namespace breaksim::render {

ConvexPolyhedron clip_by_plane(const ConvexPolyhedron& p, const Vec3& n, double d) {
  const std::size_t nv = p.vertices.size();
  std::vector<double> s(nv);
  double scale = 0;
  for (const Vec3& v : p.vertices) scale = std::max(scale, v.norm());
  bool any_out = false, any_in = false;
  for (std::size_t i = 0; i < nv; ++i) {
    s[i] = n.dot(p.vertices[i]) - d;
    if (std::abs(s[i]) < 1e-9 * scale) return p;  // plane through a vertex: skip this cut
    (s[i] > 0 ? any_out : any_in) = true;
  }
  if (!any_out || !any_in) return p;

  ConvexPolyhedron out;
  std::vector<int> keep(nv, -1);
  for (std::size_t i = 0; i < nv; ++i)
    if (s[i] < 0) keep[i] = static_cast<int>(out.vertices.size()), out.vertices.push_back(p.vertices[i]);
  std::map<std::pair<int, int>, int> cut;  // undirected edge -> new vertex
  auto cut_vertex = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = cut.find(key);
    if (it != cut.end()) return it->second;
    const double t = s[a] / (s[a] - s[b]);
    out.vertices.push_back(p.vertices[a] + t * (p.vertices[b] - p.vertices[a]));
    const int id = static_cast<int>(out.vertices.size()) - 1;
    cut.emplace(key, id);
    return id;
  };
  std::map<int, int> cap_next;  // cap loop: entry point -> exit point
  for (const auto& f : p.faces) {
    std::vector<int> poly;
    int exit_pt = -1, entry_pt = -1;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const int a = f[i], b = f[(i + 1) % f.size()];
      if (s[a] < 0) poly.push_back(keep[a]);
      if ((s[a] < 0) != (s[b] < 0)) {
        const int c = cut_vertex(a, b);
        poly.push_back(c);
        (s[a] < 0 ? exit_pt : entry_pt) = c;
      }
    }
    if (poly.size() >= 3) out.faces.push_back(poly);
    // The face runs exit -> entry along the plane; the cap runs the other way.
    if (exit_pt >= 0 && entry_pt >= 0) cap_next[entry_pt] = exit_pt;
  }
  if (cap_next.size() >= 3) {
    std::vector<int> cap;
    const int start = cap_next.begin()->first;
    int v = start;
    do {
      cap.push_back(v);
      v = cap_next.at(v);
    } while (v != start && cap.size() <= cap_next.size());
    out.faces.push_back(cap);
  }
  return out;
}

ConvexPolyhedron random_cell(double size, int planes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // An elongated box (aspect like a real fragment), cut by planes tangent to a smaller ellipsoid.
  const Vec3 h(1.0, 0.6 + 0.4 * u(rng), 0.45 + 0.35 * u(rng));
  ConvexPolyhedron p = make_box(h);
  for (int k = 0; k < planes; ++k) {
    Vec3 n(g(rng), g(rng), g(rng));
    if (n.norm() < 1e-9) continue;
    n.normalize();
    const double support = std::abs(n.x()) * h.x() + std::abs(n.y()) * h.y() + std::abs(n.z()) * h.z();
    p = clip_by_plane(p, n, support * (0.62 + 0.3 * u(rng)));
  }
  return scaled(p, size / 2.0);
}

static Snapshot make_demo_snapshot_impl(const DemoSceneOptions& o);

Snapshot make_demo_snapshot(const DemoSceneOptions& o) {
  if (o.fragments < 0 || o.fragments > 1000000) throw InputError("demo scene: fragments must be in 0..1000000");
  if (o.planes < 0 || o.planes > 200) throw InputError("demo scene: planes must be in 0..200");
  if (o.parents < 1) throw InputError("demo scene: parents must be >= 1");
  if (!(o.size > 0) || !(o.spread >= 0)) throw InputError("demo scene: size must be positive and spread >= 0");
  DemoSceneOptions o_ = o;
  if (o_.spread == 0) o_.spread = 20e-3 * std::max(1.0, std::cbrt(o.fragments / 60.0));
  return make_demo_snapshot_impl(o_);
}

static Snapshot make_demo_snapshot_impl(const DemoSceneOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g;
  Snapshot s;
  s.time = o.time;
  s.up = Vec3::UnitZ();
  AnvilState anvil;
  anvil.half_extents = Vec3(0.85 * o.spread, 0.85 * o.spread, 0.15 * o.spread);
  anvil.translation = Vec3(0, 0, -anvil.half_extents.z());  // top face at z = 0
  s.anvil = anvil;
  // Parent centres on a circle; fragments in a cloud around their parent.
  for (int i = 0; i < o.fragments; ++i) {
    BodyState b;
    b.id = 100 + i;
    const int parent = i % o.parents;
    b.parent_id = parent;
    b.generation = 1 + static_cast<int>(u(rng) * u(rng) * 3);  // mostly 1, some 2 and 3
    const double size = o.size * (0.35 + 1.05 * u(rng));
    b.shape = random_cell(size, o.planes, rng());
    b.sieve_size = sieve_size(b.shape);
    b.rotation = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    const double a = 2 * M_PI * (parent + 0.5) / o.parents;
    const Vec3 c = o.parents > 1 ? Vec3(0.5 * o.spread * Vec3(std::cos(a), std::sin(a), 0)) : Vec3(Vec3::Zero());
    const double r = 0.5 * o.spread * std::sqrt(u(rng)), phi = 2 * M_PI * u(rng);
    b.translation = c + Vec3(r * std::cos(phi), r * std::sin(phi), 0.6 * size + 0.8 * o.spread * u(rng) * u(rng));
    // Smaller fragments, higher generations and fragments near the anvil took more energy.
    b.absorbed_energy = 40.0 + 300.0 * b.generation * std::exp(-b.translation.z() / o.spread) * (0.5 + u(rng));
    s.bodies.push_back(std::move(b));
  }
  s.fines_count = 3 * o.fragments;
  s.fines_mass = 2.7e3 * std::pow(0.3 * o.size, 3) * s.fines_count;
  return s;
}

}  // namespace breaksim::render
