// Voro++ passes over a convex region (internal/tessellation.hpp).
#include "fragmenter/internal/tessellation.hpp"

#include <voro++.hh>

#include <algorithm>
#include <cmath>

namespace breaksim::fragmenter::detail {

void polyhedron_from(const std::vector<double>& verts, const std::vector<int>& fverts, ConvexPolyhedron& poly) {
  poly.vertices.resize(verts.size() / 3);
  for (size_t k = 0; k < poly.vertices.size(); ++k) poly.vertices[k] = Vec3(verts[3 * k], verts[3 * k + 1], verts[3 * k + 2]);
  poly.faces.clear();
  for (size_t k = 0; k < fverts.size();) {
    const int m = fverts[k++];
    poly.faces.emplace_back(fverts.begin() + k, fverts.begin() + k + m);
    k += m;
  }
}

// Box container around the region, every cell clipped by the region's face planes (nplane,
// relative to the seed, skipped when the plane cannot reach the cell).
// weights == nullptr: plain Voronoi (container); else radical (container_poly, r = sqrt(w - min w)).
struct Tessellator::Impl {
  explicit Impl(const Region& u) : u_(u) {
    lo_ = u.lo - Vec3::Constant(1e-3);
    hi_ = u.hi + Vec3::Constant(1e-3);
  }

  Tessellation run(const std::vector<Vec3>& seeds, const std::vector<double>* weights, bool extract) {
    const int n = static_cast<int>(seeds.size());
    cells_computed_ += n;
    Tessellation t;
    t.cells.resize(n);
    if (weights) {
      if (!poly_ || n != poly_n_) {
        int nx, ny, nz;
        grid(n, nx, ny, nz);
        poly_ = std::make_unique<voro::container_poly>(lo_.x(), hi_.x(), lo_.y(), hi_.y(), lo_.z(), hi_.z(), nx, ny, nz, false,
                                                       false, false, 8);
        poly_n_ = n;
      } else {
        poly_->clear();
      }
      const double wmin = *std::min_element(weights->begin(), weights->end());
      for (int i = 0; i < n; ++i) poly_->put(i, seeds[i].x(), seeds[i].y(), seeds[i].z(), std::sqrt((*weights)[i] - wmin));
      compute(*poly_, t, extract);
    } else {
      int nx, ny, nz;
      grid(n, nx, ny, nz);
      voro::container con(lo_.x(), hi_.x(), lo_.y(), hi_.y(), lo_.z(), hi_.z(), nx, ny, nz, false, false, false, 8);
      for (int i = 0; i < n; ++i) con.put(i, seeds[i].x(), seeds[i].y(), seeds[i].z());
      compute(con, t, extract);
    }
    for (const CellData& cd : t.cells) t.empty += cd.volume > 0 ? 0 : 1;
    return t;
  }

  void grid(int n, int& nx, int& ny, int& nz) const {
    const Vec3 ext = hi_ - lo_;
    const double per = std::cbrt(n / (5.0 * ext.prod()));  // about 5 seeds per block
    auto blocks = [&](double e) { return std::clamp(static_cast<int>(e * per + 0.5), 1, 64); };
    nx = blocks(ext.x());
    ny = blocks(ext.y());
    nz = blocks(ext.z());
  }

  template <class Con>
  void compute(Con& con, Tessellation& t, bool extract) {
    voro::c_loop_all vl(con);
    if (!vl.start()) return;
    do {
      const int id = vl.pid();
      double x, y, z;
      vl.pos(x, y, z);
      CellData& cd = t.cells[id];
      if (!con.compute_cell(c_, vl)) continue;
      const Vec3 s(x, y, z);
      const double mrs = c_.max_radius_squared();  // (2 R)^2, R = farthest vertex from the seed
      bool alive = true;
      for (size_t f = 0; f < u_.planes.size() && alive; ++f) {
        const Plane& pl = u_.planes[f];
        const double h = pl.d - pl.n.dot(s);
        if (4.0 * h * h >= mrs && h > 0) continue;  // the whole cell is inside this face plane
        alive = c_.nplane(pl.n.x(), pl.n.y(), pl.n.z(), 2.0 * h, -1 - static_cast<int>(f));
      }
      if (!alive) continue;
      cd.volume = c_.volume();
      if (!(cd.volume > 0)) {
        cd.volume = 0.0;
        continue;
      }
      c_.neighbors(cd.nbr);
      c_.face_areas(cd.area);
      if (extract) {
        c_.vertices(x, y, z, verts_);
        c_.face_vertices(fverts_);
        polyhedron_from(verts_, fverts_, cd.poly);
      }
    } while (vl.inc());
  }

  const Region& u_;
  Vec3 lo_, hi_;
  std::unique_ptr<voro::container_poly> poly_;
  int poly_n_ = -1;
  long long cells_computed_ = 0;
  voro::voronoicell_neighbor c_;
  std::vector<double> verts_;
  std::vector<int> fverts_;
};

Tessellator::Tessellator(const Region& u) : impl_(std::make_unique<Impl>(u)) {}
Tessellator::~Tessellator() = default;
long long Tessellator::cells_computed() const { return impl_->cells_computed_; }
Tessellation Tessellator::run(const std::vector<Vec3>& seeds, const std::vector<double>* weights, bool extract) {
  return impl_->run(seeds, weights, extract);
}

}  // namespace breaksim::fragmenter::detail
