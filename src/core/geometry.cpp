#include "core/geometry.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>

namespace breaksim {

MassProperties mass_properties(const ConvexPolyhedron& p) {
  MassProperties out;
  if (p.vertices.empty()) return out;
  // Integrate relative to a reference point inside the bounds to keep round-off small.
  Vec3 ref = Vec3::Zero();
  for (const Vec3& v : p.vertices) ref += v;
  ref /= static_cast<double>(p.vertices.size());

  double vol6 = 0.0;           // 6 x volume
  Vec3 first = Vec3::Zero();   // 24 x first moment
  Mat3 second = Mat3::Zero();  // 120 x second moment  int x x^T dV
  for (const auto& face : p.faces) {
    const Vec3 a = p.vertices[face[0]] - ref;
    for (size_t k = 1; k + 1 < face.size(); ++k) {
      const Vec3 b = p.vertices[face[k]] - ref;
      const Vec3 c = p.vertices[face[k + 1]] - ref;
      // Tetrahedron (0, a, b, c): det = 6 V; int x dV = det/24 (a+b+c);
      // int x x^T dV = det/120 (a a^T + b b^T + c c^T + s s^T), s = a+b+c.
      const double det = a.dot(b.cross(c));
      const Vec3 s = a + b + c;
      vol6 += det;
      first += det * s;
      second += det * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
  }
  out.volume = vol6 / 6.0;
  if (out.volume == 0.0) return out;
  const Vec3 cen_rel = first / (4.0 * vol6);          // (first/24) / (vol6/6)
  Mat3 cov = second / 120.0;                          // about ref
  cov -= out.volume * cen_rel * cen_rel.transpose();  // shift to centroid
  out.centroid = ref + cen_rel;
  out.inertia_per_density = cov.trace() * Mat3::Identity() - cov;
  return out;
}

PrincipalFrame principal_frame(const Mat3& inertia) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(inertia);
  PrincipalFrame f;
  f.moments = es.eigenvalues();
  f.axes = es.eigenvectors();
  // Deterministic signs: the largest-magnitude component of each of the first two axes is
  // positive; the third completes a right-handed frame.
  for (int k = 0; k < 2; ++k) {
    Eigen::Index i = 0;
    f.axes.col(k).cwiseAbs().maxCoeff(&i);
    if (f.axes(i, k) < 0) f.axes.col(k) *= -1.0;
  }
  f.axes.col(2) = f.axes.col(0).cross(f.axes.col(1));
  return f;
}

namespace {
// Extents of p along the columns of the orthonormal frame R, and the box volume.
Vec3 extents_in(const ConvexPolyhedron& p, const Mat3& R) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& v : p.vertices) {
    const Vec3 q = R.transpose() * v;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

// extents_in with an early exit: false as soon as the box of the vertices seen so far is not
// below `limit` (the box only grows with more vertices, so such a frame cannot win); else true
// with the full extents in `x`. Same arithmetic as extents_in, so a winning frame's extents are
// bitwise the same.
bool extents_below(const ConvexPolyhedron& p, const Mat3& R, double limit, Vec3& x) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& v : p.vertices) {
    const Vec3 q = R.transpose() * v;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    if (!((hi - lo).prod() < limit)) return false;
  }
  x = hi - lo;
  return x.prod() < limit;
}
}  // namespace

// Faces whose normal and edges give candidate boxes: all of them up to kMaxBoxFaces, else the
// kMaxBoxFaces largest (areas rounded to 1e-9 of the largest, so that rounding after a rotation
// does not reorder them), so that a 200k-vertex hull costs a few candidates, not 10^6.
constexpr size_t kMaxBoxFaces = 64;
std::vector<size_t> box_faces(const ConvexPolyhedron& p) {
  std::vector<size_t> idx(p.faces.size());
  for (size_t f = 0; f < idx.size(); ++f) idx[f] = f;
  if (idx.size() <= kMaxBoxFaces) return idx;
  std::vector<double> area(p.faces.size());
  double amax = 0;
  for (size_t f = 0; f < p.faces.size(); ++f) {
    Vec3 nn = Vec3::Zero();
    const auto& face = p.faces[f];
    for (size_t k = 0; k < face.size(); ++k) nn += p.vertices[face[k]].cross(p.vertices[face[(k + 1) % face.size()]]);
    area[f] = 0.5 * nn.norm();
    amax = std::max(amax, area[f]);
  }
  for (double& a : area) a = std::round(a / (amax * 1e-9));
  std::stable_sort(idx.begin(), idx.end(), [&](size_t x, size_t y) { return area[x] > area[y]; });
  idx.resize(kMaxBoxFaces);
  return idx;
}

namespace {
// For skipping candidate boxes that cannot win: a lower bound on the volume of every box with
// one axis along the unit vector n. Such a box is at least as long along n as the body
// (h = the extent of the vertices along n), and its cross-section at least as large as the
// body's projection on the plane normal to n, whose area is half the sum of |a_f . n| over
// the faces' area vectors a_f (a closed convex surface covers its projection twice).
struct BoxBound {
  const ConvexPolyhedron& p;
  std::vector<Vec3> area;  // the faces' area vectors (unit: m^2)
  explicit BoxBound(const ConvexPolyhedron& poly) : p(poly), area(poly.faces.size(), Vec3::Zero()) {
    for (size_t f = 0; f < p.faces.size(); ++f) {
      const auto& face = p.faces[f];
      const Vec3& o = p.vertices[face[0]];
      for (size_t k = 1; k + 1 < face.size(); ++k) area[f] += (p.vertices[face[k]] - o).cross(p.vertices[face[k + 1]] - o);
      area[f] *= 0.5;
    }
  }
  double volume_below(const Vec3& n) const {
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3& v : p.vertices) {
      const double d = n.dot(v);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    double projected = 0.0;
    for (const Vec3& a : area) projected += std::abs(a.dot(n));
    return (hi - lo) * 0.5 * projected;
  }
  // True when no box with an axis along n can beat `best_volume` as the search compares
  // (volume < best_volume (1 - 1e-12)): the bound, less a margin far above its rounding, is
  // not below best_volume. Skipping such candidates changes no result, bit for bit.
  bool cannot_beat(const Vec3& n, double best_volume) const {
    return std::isfinite(best_volume) && volume_below(n) * (1 - 1e-9) >= best_volume;
  }
};
}  // namespace

Vec3 principal_box_extents(const ConvexPolyhedron& p) {
  // Candidate boxes: the principal frame of inertia, and every frame with one axis along a face
  // normal and one along an edge of that face. The smallest of them is the body's box (exact for
  // boxes and cubes, whose isotropic inertia leaves the principal axes arbitrary).
  //
  // Equal principal moments leave the principal axes arbitrary (set by rounding), so that box
  // would depend on the body's orientation: with two equal moments the candidates are the unique
  // axis with each edge direction projected normal to it; with three, the principal box is
  // left out. Every candidate then depends on the shape only, never on its orientation.
  const MassProperties mp = mass_properties(p);
  const PrincipalFrame pf = principal_frame(mp.inertia_per_density);
  const Vec3 I = pf.moments;
  const double tol = 1e-9 * std::max({std::abs(I[0]), std::abs(I[1]), std::abs(I[2]), 1e-300});
  const bool e01 = std::abs(I[0] - I[1]) <= tol, e12 = std::abs(I[1] - I[2]) <= tol, e02 = std::abs(I[0] - I[2]) <= tol;
  Mat3 best_R = Mat3::Identity();
  Vec3 best = Vec3::Constant(INFINITY);
  double best_volume = INFINITY;
  const std::vector<size_t> faces = box_faces(p);
  const BoxBound bound(p);
  auto candidate = [&](const Mat3& R) {
    Vec3 x;
    if (extents_below(p, R, best_volume * (1 - 1e-12), x)) {
      best_volume = x.prod();
      best = x;
      best_R = R;
    }
  };
  if (!e01 && !e12 && !e02) {
    best_R = pf.axes;
    best = extents_in(p, best_R);
    best_volume = best.prod();
  } else if (!(e01 && e12)) {
    const int unique = e12 ? 0 : (e02 ? 1 : 2);
    const Vec3 a = pf.axes.col(unique).normalized();
    for (size_t f : faces) {
      const auto& face = p.faces[f];
      for (size_t k = 0; k < face.size(); ++k) {
        Vec3 e = p.vertices[face[(k + 1) % face.size()]] - p.vertices[face[k]];
        e -= e.dot(a) * a;
        if (!(e.norm() > 1e-9 * (p.vertices[face[k]].norm() + 1e-300))) continue;
        e.normalize();
        Mat3 R;
        R.col(0) = a;
        R.col(1) = e;
        R.col(2) = a.cross(e);
        candidate(R);
      }
    }
  }
  for (size_t f : faces) {
    Vec3 n;
    double d;
    face_plane(p, f, n, d);
    if (!n.allFinite()) continue;
    // Every candidate of this face has its first axis along n.
    if (bound.cannot_beat(n, best_volume)) continue;
    const auto& face = p.faces[f];
    for (size_t k = 0; k < face.size(); ++k) {
      Vec3 e = p.vertices[face[(k + 1) % face.size()]] - p.vertices[face[k]];
      e -= e.dot(n) * n;
      if (!(e.norm() > 0)) continue;
      e.normalize();
      Mat3 R;
      R.col(0) = n;
      R.col(1) = e;
      R.col(2) = n.cross(e);
      Vec3 x;
      if (extents_below(p, R, best_volume * (1 - 1e-12), x)) {
        best_volume = x.prod();
        best = x;
        best_R = R;
      }
    }
  }
  std::sort(best.data(), best.data() + 3, std::greater<double>());
  return best;
}

double sieve_size(const ConvexPolyhedron& p) { return principal_box_extents(p)[1]; }

ConvexPolyhedron scaled_to_sieve_size(const ConvexPolyhedron& shape, double size) {
  ConvexPolyhedron p = shape;
  const Vec3 c = mass_properties(p).centroid;
  for (Vec3& v : p.vertices) v -= c;
  return scaled(p, size / sieve_size(p));
}

ConvexPolyhedron transformed(const ConvexPolyhedron& p, const Mat3& R, const Vec3& t) {
  ConvexPolyhedron q = p;
  for (Vec3& v : q.vertices) v = R * v + t;
  return q;
}

ConvexPolyhedron scaled(const ConvexPolyhedron& p, double s) {
  ConvexPolyhedron q = p;
  for (Vec3& v : q.vertices) v *= s;
  return q;
}

void face_plane(const ConvexPolyhedron& p, size_t f, Vec3& n, double& d) {
  // Newell's method: robust normal of a planar polygon.
  const auto& face = p.faces[f];
  Vec3 nn = Vec3::Zero();
  Vec3 c = Vec3::Zero();
  for (size_t k = 0; k < face.size(); ++k) {
    const Vec3& a = p.vertices[face[k]];
    const Vec3& b = p.vertices[face[(k + 1) % face.size()]];
    nn += a.cross(b);
    c += a;
  }
  c /= static_cast<double>(face.size());
  n = nn.normalized();
  d = n.dot(c);
}

void bounds(const ConvexPolyhedron& p, Vec3& lo, Vec3& hi) {
  lo = Vec3::Constant(1e300);
  hi = Vec3::Constant(-1e300);
  for (const Vec3& v : p.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
}

std::string check_convex_polyhedron(const ConvexPolyhedron& p, double tol) {
  // O(E log E): edges sorted, not a faces x vertices scan (a 200k-vertex mesh is checked in
  // well under a second). A closed, consistently oriented, connected surface that is convex at
  // every edge and every vertex bounds a convex body (van Heijenoort's theorem), so local
  // tests suffice.
  if (p.vertices.size() < 4) return "fewer than 4 vertices";
  if (p.faces.size() < 4) return "fewer than 4 faces";
  for (const Vec3& v : p.vertices) {
    if (!v.allFinite()) return "a vertex is not finite";
  }
  const int nv = static_cast<int>(p.vertices.size());
  struct Edge {
    int a, b, face;
  };
  std::vector<Edge> edges;
  for (size_t f = 0; f < p.faces.size(); ++f) {
    const auto& face = p.faces[f];
    if (face.size() < 3) return "a face has fewer than 3 vertices";
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      if (a < 0 || a >= nv || b < 0 || b >= nv) return "a face index is out of range";
      if (a == b) return "a face repeats a vertex";
      edges.push_back({a, b, static_cast<int>(f)});
    }
  }
  auto less = [](const Edge& x, const Edge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; };
  std::sort(edges.begin(), edges.end(), less);
  for (size_t i = 1; i < edges.size(); ++i) {
    if (edges[i].a == edges[i - 1].a && edges[i].b == edges[i - 1].b) {
      return "an edge is used twice in the same direction (faces not consistently oriented)";
    }
  }
  // Twin of each directed edge; faces joined through twins (union-find) must be one surface.
  std::vector<int> twin_face(edges.size());
  std::vector<int> parent(p.faces.size());
  for (size_t f = 0; f < parent.size(); ++f) parent[f] = static_cast<int>(f);
  auto root = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t i = 0; i < edges.size(); ++i) {
    const Edge key{edges[i].b, edges[i].a, 0};
    auto it = std::lower_bound(edges.begin(), edges.end(), key, less);
    if (it == edges.end() || it->a != key.a || it->b != key.b) {
      return "the surface is open (an edge belongs to one face only)";
    }
    twin_face[i] = it->face;
    parent[root(edges[i].face)] = root(it->face);
  }
  for (size_t f = 1; f < p.faces.size(); ++f) {
    if (root(static_cast<int>(f)) != root(0)) return "the surface has more than one part";
  }
  const MassProperties mp = mass_properties(p);
  Vec3 lo, hi;
  bounds(p, lo, hi);
  const double size = (hi - lo).maxCoeff();
  if (!(mp.volume > 1e-12 * size * size * size)) return "zero or negative volume";
  std::vector<Vec3> normal(p.faces.size());
  std::vector<double> offset(p.faces.size());
  for (size_t f = 0; f < p.faces.size(); ++f) {
    face_plane(p, f, normal[f], offset[f]);
    if (!normal[f].allFinite()) return "a face has zero area";
    for (int i : p.faces[f]) {
      if (std::abs(normal[f].dot(p.vertices[i]) - offset[f]) > tol * size) return "a face is not planar";
    }
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    const int f = edges[i].face, g = twin_face[i];
    for (int k : p.faces[g]) {
      if (normal[f].dot(p.vertices[k]) - offset[f] > tol * size) {
        return "not convex (a vertex lies outside a face plane)";
      }
    }
  }
  // Convex at every vertex: the face angles around it sum to at most 2 pi (a star wrapping
  // around twice has convex edges but not a convex vertex).
  std::vector<double> angle(p.vertices.size(), 0.0);
  for (const auto& face : p.faces) {
    for (size_t k = 0; k < face.size(); ++k) {
      const Vec3& v = p.vertices[face[k]];
      const Vec3 u = p.vertices[face[(k + face.size() - 1) % face.size()]] - v;
      const Vec3 w = p.vertices[face[(k + 1) % face.size()]] - v;
      angle[face[k]] += std::atan2(u.cross(w).norm(), u.dot(w));
    }
  }
  for (double a : angle) {
    if (a > 2 * M_PI * (1 + 1e-6)) return "not convex (the faces around a vertex wrap more than once)";
  }
  return {};
}

ConvexPolyhedron make_box(const Vec3& h) {
  ConvexPolyhedron b;
  for (int i = 0; i < 8; ++i) {
    b.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  b.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return b;
}

}  // namespace breaksim
