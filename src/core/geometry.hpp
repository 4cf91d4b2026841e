#pragma once
/// \file Convex polyhedra and their exact mass properties (SI units throughout).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace breaksim {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// A closed convex polyhedron: vertices (m) and faces as vertex-index loops, counter-clockwise
/// seen from outside (outward normals by the right-hand rule).
struct ConvexPolyhedron {
  std::vector<Vec3> vertices;           ///< vertex positions (unit: m)
  std::vector<std::vector<int>> faces;  ///< each face: >= 3 indices into `vertices`, CCW from outside
};

/// Mass properties of a homogeneous polyhedron per unit density.
struct MassProperties {
  double volume = 0.0;                      ///< (unit: m^3)
  Vec3 centroid = Vec3::Zero();             ///< centre of volume (unit: m)
  Mat3 inertia_per_density = Mat3::Zero();  ///< inertia tensor about the centroid divided by density (unit: m^5)
};

/// Exact volume, centroid and inertia from polyhedral integrals (divergence theorem over a
/// fan of tetrahedra). Faces must be consistently oriented; the polyhedron need not be convex.
MassProperties mass_properties(const ConvexPolyhedron& p);

/// Principal frame of a body: rotation whose columns are the principal axes (right-handed,
/// ordered by ascending principal moment) and the moments (unit: m^5 per density).
struct PrincipalFrame {
  Mat3 axes = Mat3::Identity();
  Vec3 moments = Vec3::Zero();
};
/// Eigen-decomposition of an inertia tensor, deterministic axis signs.
PrincipalFrame principal_frame(const Mat3& inertia);

/// Extents (unit: m), sorted descending, of the body's box: the smallest-volume box among the
/// box aligned with the principal axes of inertia and the boxes aligned with a face normal and
/// one edge of that face (an approximation of the minimal bounding box, exact for boxes).
/// Independent of the body's orientation: equal principal moments (arbitrary axes) are replaced
/// by intrinsic candidates; above 64 faces only the 64 largest give candidates.
Vec3 principal_box_extents(const ConvexPolyhedron& p);

/// The project's one definition of particle size ("sieve size", unit: m): the second-largest
/// extent of the body's box (principal_box_extents). A body of this size passes a square sieve
/// aperture of about that size; a cube of edge a has sieve size a, at any orientation.
double sieve_size(const ConvexPolyhedron& p);

/// `shape` translated to its centroid and scaled so that its sieve size is `size` (unit: m).
ConvexPolyhedron scaled_to_sieve_size(const ConvexPolyhedron& shape, double size);

/// Returns p with every vertex mapped by x -> R x + t.
ConvexPolyhedron transformed(const ConvexPolyhedron& p, const Mat3& R, const Vec3& t);
/// Returns p scaled about the origin by factor s (> 0).
ConvexPolyhedron scaled(const ConvexPolyhedron& p, double s);

/// Checks that p is a valid closed convex polyhedron: >= 4 vertices, >= 4 faces, every index in
/// range, every edge shared by exactly two faces with opposite orientation, one connected
/// surface, positive volume, planar faces, and convex at every edge (the neighbour face's
/// vertices on or behind the face plane) and vertex (relative tolerance `tol` of the size).
/// O(E log E) in the number of edges.
/// Returns an empty string when valid, otherwise what is wrong.
std::string check_convex_polyhedron(const ConvexPolyhedron& p, double tol = 1e-9);

/// Outward unit normal and offset of face f: n . x = d for points x on the face.
void face_plane(const ConvexPolyhedron& p, size_t f, Vec3& n, double& d);

/// Axis-aligned bounds of the vertices.
void bounds(const ConvexPolyhedron& p, Vec3& lo, Vec3& hi);

/// Built-in shapes, centred near the origin (unit: m).
ConvexPolyhedron make_box(const Vec3& half_extents);

}  // namespace breaksim
