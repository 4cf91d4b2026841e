#include "sim/convex_hull.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace breaksim::sim {

ConvexPolyhedron convex_hull(const std::vector<Vec3>& points) {
  if (points.size() < 4) throw InputError("convex hull: fewer than 4 points");
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const Vec3& p : points) {
    if (!p.allFinite()) throw InputError("convex hull: a point is not finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 centre = 0.5 * (lo + hi);
  const double scale = (hi - lo).maxCoeff();
  if (!(scale > 0)) throw InputError("convex hull: all points coincide");
  // Bullet quantises coordinates internally: work on points normalised to unit size.
  std::vector<double> coords;
  coords.reserve(3 * points.size());
  for (const Vec3& p : points) {
    const Vec3 q = (p - centre) / scale;
    coords.insert(coords.end(), {q.x(), q.y(), q.z()});
  }
  btConvexHullComputer hc;
  hc.compute(coords.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(points.size()), 0, 0);
  ConvexPolyhedron out;
  for (int i = 0; i < hc.vertices.size(); ++i) {
    const btVector3& v = hc.vertices[i];
    out.vertices.push_back(centre + scale * Vec3(v.x(), v.y(), v.z()));
  }
  for (int f = 0; f < hc.faces.size(); ++f) {
    std::vector<int> loop;
    const btConvexHullComputer::Edge* start = &hc.edges[hc.faces[f]];
    const btConvexHullComputer::Edge* e = start;
    do {
      loop.push_back(e->getTargetVertex());
      e = e->getNextEdgeOfFace();
    } while (e != start && loop.size() <= out.vertices.size());
    out.faces.push_back(std::move(loop));
  }
  if (out.faces.size() < 4 || mass_properties(out).volume == 0.0) {
    throw InputError("convex hull: the points are coplanar (zero volume)");
  }
  if (mass_properties(out).volume < 0) {
    for (auto& f : out.faces) std::reverse(f.begin(), f.end());
  }
  return out;
}

ConvexPolyhedron simplify_hull(const ConvexPolyhedron& p, int max_vertices) {
  if (max_vertices <= 0 || static_cast<int>(p.vertices.size()) <= max_vertices) return p;
  max_vertices = std::max(max_vertices, 4);
  const size_t n = p.vertices.size();
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : p.vertices) c += v;
  c /= static_cast<double>(n);
  // Farthest-point sampling: start at the vertex farthest from the mean, then repeatedly add
  // the vertex farthest from the chosen set. Ties go to the lowest index.
  std::vector<double> dist(n);
  size_t first = 0;
  for (size_t i = 0; i < n; ++i) {
    if ((p.vertices[i] - c).squaredNorm() > (p.vertices[first] - c).squaredNorm()) first = i;
  }
  std::vector<Vec3> chosen{p.vertices[first]};
  for (size_t i = 0; i < n; ++i) dist[i] = (p.vertices[i] - p.vertices[first]).squaredNorm();
  while (static_cast<int>(chosen.size()) < max_vertices) {
    const size_t k = static_cast<size_t>(std::max_element(dist.begin(), dist.end()) - dist.begin());
    chosen.push_back(p.vertices[k]);
    for (size_t i = 0; i < n; ++i) dist[i] = std::min(dist[i], (p.vertices[i] - p.vertices[k]).squaredNorm());
  }
  return convex_hull(chosen);
}

}  // namespace breaksim::sim
