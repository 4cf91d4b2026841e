#pragma once
/// \file Internal to the fragmenter (src/fragmenter only, and its tests): Voro++ passes over a
/// convex region, behind an interface without Voro++ types (Voro++ is linked PRIVATE: only
/// src/fragmenter/*.cpp include it). Unit-size coordinates.
#include <memory>
#include <vector>

#include "core/geometry.hpp"
#include "fragmenter/internal/region.hpp"

namespace breaksim::fragmenter::detail {

/// One cell of a pass.
struct CellData {
  double volume = 0.0;       ///< Voro++ volume, unit coordinates; 0 = empty cell
  std::vector<int> nbr;      ///< neighbour id per face (>= 0: another cell; < 0: a region face)
  std::vector<double> area;  ///< area per face
  ConvexPolyhedron poly;     ///< unit coordinates, filled when extracting (face loops as Voro++ gives them)
};

/// The cells of one pass, in seed order.
struct Tessellation {
  std::vector<CellData> cells;
  int empty = 0;  ///< cells that came out empty
};

/// The polyhedron of a Voro++ cell from its vertex list (x, y, z per vertex) and its face list
/// (vertex count, then the indices, per face), as voronoicell::vertices / face_vertices give them.
void polyhedron_from(const std::vector<double>& verts, const std::vector<int>& fverts, ConvexPolyhedron& poly);

/// Voro++ passes over one region: box container around it, every cell clipped by the region's
/// face planes (skipped when the plane cannot reach the cell). The radical container is built
/// once per seed count and reused (clear + put): building it costs about a tenth of a pass.
class Tessellator {
public:
  /// `u` must outlive the tessellator.
  explicit Tessellator(const Region& u);
  ~Tessellator();
  Tessellator(const Tessellator&) = delete;
  Tessellator& operator=(const Tessellator&) = delete;

  /// Cell computations of every pass so far (a plain tessellation of n cells counts n).
  long long cells_computed() const;

  /// One pass. weights == nullptr: plain Voronoi; else radical (power) cells with weights w
  /// (unit length^2, radius sqrt(w - min w)). `extract`: fill every cell's polyhedron.
  Tessellation run(const std::vector<Vec3>& seeds, const std::vector<double>* weights, bool extract);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace breaksim::fragmenter::detail
