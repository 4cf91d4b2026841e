#pragma once
/// \file Internal to the fragmenter (src/fragmenter only, and its tests): the convex regions the
/// fragmenter cuts, the seed checks that keep Voro++ from exit(), and the quantile table of a
/// target distribution. Unit-size coordinates: the parent scaled to sieve size 1 about its centroid.
#include <cmath>
#include <vector>

#include "core/geometry.hpp"
#include "core/size_distribution.hpp"

namespace breaksim::fragmenter::detail {

/// Seeds closer than this (unit-size coordinates) are near-duplicates (Voro++ tolerance ~1e-11).
inline constexpr double kMinSeedDistance = 1e-6;
/// Seeds must lie at least this far inside every face plane (unit-size coordinates).
inline constexpr double kSeedInset = 1e-9;
/// Hard bound of the cell count accepted by any entry point, whatever the settings.
inline constexpr int kMaxCellsHard = 200000;

inline constexpr double kPi = 3.14159265358979323846;

/// Radius of the ball of volume v.
inline double equivalent_radius(double v) { return std::cbrt(3.0 * v / (4.0 * kPi)); }

/// A face plane.
struct Plane {
  Vec3 n;    ///< outward unit normal
  double d;  ///< n . x <= d inside
};

/// A convex region of the unit-size parent (the parent itself, or one power cell of it that is
/// cut further): its face planes and bounding box, unit coordinates.
struct Region {
  std::vector<Plane> planes;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< bounding box
  double volume = 0.0;
};

/// The distinct face planes of a polyhedron (CCW from outside); degenerate faces carry none.
std::vector<Plane> face_planes(const ConvexPolyhedron& p);

/// True if `x` lies at least `inset` inside every plane of `u`.
bool inside(const Region& u, const Vec3& x, double inset);

/// The region of one power cell (unit coordinates): oriented CCW from outside (an inward
/// orientation is reversed), its face planes and bounding box; `centroid` is set.
Region region_of_cell(ConvexPolyhedron poly, Vec3& centroid);

/// Throws InputError unless the seeds are finite, strictly inside `u` (kSeedInset), no two closer
/// than kMinSeedDistance, and at most kMaxCellsHard.
void check_seeds(const Region& u, const std::vector<Vec3>& s);

/// The target's quantiles tabulated once (1024 sizes, log-spaced from d_min / 2 to L; linear in
/// log size between them): the plan asks for thousands of them, and each inversion of the
/// monotone cubic costs a root search. x(p): unit size at retained mass fraction p (from the top).
class Quantiles {
public:
  Quantiles(const SizeDistribution& target, double L, double d_min) : lx_(kN), ret_(kN) {
    const double a = std::log(0.5 * d_min / L);
    for (int i = 0; i < kN; ++i) {
      lx_[i] = a * (1.0 - static_cast<double>(i) / (kN - 1));
      ret_[i] = 1.0 - target.passing(std::exp(lx_[i]) * L) / 100.0;
    }
    ret_[kN - 1] = 0.0;
  }
  /// Unit size at retained mass fraction p (1 at p <= 0; d_min / 2 / L beyond the table).
  double x(double p) const {
    if (p <= 0) return 1.0;
    if (p >= ret_[0]) return std::exp(lx_[0]);
    int lo = 0, hi = kN - 1;  // ret_ is non-increasing: the last lo with ret_[lo] >= p
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (ret_[mid] >= p ? lo : hi) = mid;
    }
    const double f = ret_[lo] > ret_[hi] ? (ret_[lo] - p) / (ret_[lo] - ret_[hi]) : 0.0;
    return std::exp(lx_[lo] + f * (lx_[hi] - lx_[lo]));
  }

private:
  static constexpr int kN = 1024;
  std::vector<double> lx_, ret_;
};

}  // namespace breaksim::fragmenter::detail
