#include "fragmenter/internal/region.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/error.hpp"

namespace breaksim::fragmenter::detail {

// The distinct face planes of a polyhedron (CCW from outside); degenerate faces carry none.
std::vector<Plane> face_planes(const ConvexPolyhedron& p) {
  std::vector<Plane> planes;
  for (size_t f = 0; f < p.faces.size(); ++f) {
    Plane pl;
    face_plane(p, f, pl.n, pl.d);
    if (!pl.n.allFinite()) continue;
    bool dup = false;
    for (const Plane& q : planes) dup = dup || (q.n.dot(pl.n) > 1 - 1e-12 && std::abs(q.d - pl.d) < 1e-12);
    if (!dup) planes.push_back(pl);
  }
  return planes;
}

bool inside(const Region& u, const Vec3& x, double inset) {
  for (const Plane& pl : u.planes) {
    if (!(pl.n.dot(x) <= pl.d - inset)) return false;
  }
  return true;
}

// The region of one power cell (unit coordinates): oriented CCW from outside, its face planes
// (degenerate faces carry none) and its bounding box.
Region region_of_cell(ConvexPolyhedron poly, Vec3& centroid) {
  MassProperties mp = mass_properties(poly);
  if (mp.volume < 0) {
    for (auto& f : poly.faces) std::reverse(f.begin(), f.end());
    mp = mass_properties(poly);
  }
  Region r;
  r.volume = mp.volume;
  centroid = mp.centroid;
  r.planes = face_planes(poly);
  bounds(poly, r.lo, r.hi);
  return r;
}

// Every check that keeps Voro++ away from exit(): finite seeds strictly inside the parent, no
// near-duplicates, a bounded count.
void check_seeds(const Region& u, const std::vector<Vec3>& s) {
  if (s.empty()) throw InputError("fragmenter: no seeds");
  if (s.size() > static_cast<size_t>(kMaxCellsHard)) {
    throw InputError("fragmenter: " + std::to_string(s.size()) + " seeds exceed the bound of " + std::to_string(kMaxCellsHard));
  }
  for (size_t i = 0; i < s.size(); ++i) {
    if (!s[i].allFinite()) throw InputError("fragmenter: seed " + std::to_string(i) + " is not finite");
    for (const Plane& pl : u.planes) {
      if (!(pl.n.dot(s[i]) - pl.d < -kSeedInset)) {
        throw InputError("fragmenter: seed " + std::to_string(i) + " is not strictly inside the parent");
      }
    }
  }
  std::vector<int> order(s.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return s[a].x() < s[b].x(); });
  for (size_t a = 0; a < order.size(); ++a) {
    for (size_t b = a + 1; b < order.size() && s[order[b]].x() - s[order[a]].x() < kMinSeedDistance; ++b) {
      if ((s[order[a]] - s[order[b]]).norm() < kMinSeedDistance) {
        throw InputError("fragmenter: seeds " + std::to_string(order[a]) + " and " + std::to_string(order[b]) +
                         " are closer than 1e-6 of the parent size");
      }
    }
  }
}

}  // namespace breaksim::fragmenter::detail
