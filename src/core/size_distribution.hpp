#pragma once
/// \file Cumulative mass size distributions (sizes in m, passing in mass %).
#include <memory>
#include <vector>

namespace breaksim {

/// A monotone cumulative mass distribution: percent of mass passing a sieve of size x.
///
/// Built from points (x_i, P_i) with x ascending and P non-decreasing, P > 0, the last point at
/// 100 %. Between points it is a monotone cubic (PCHIP, Boost.Math) in (ln x, ln P), linear in
/// log-log for fewer than four points; below the smallest point it is a power law with the
/// log-log slope of the two smallest points (or an explicit exponent); above the top size, 100 %.
class SizeDistribution {
public:
  /// Throws InputError if the points are not a valid monotone table.
  SizeDistribution(std::vector<double> sizes_m, std::vector<double> passing_percent,
                   double tail_exponent = -1.0 /* < 0: from the two smallest points */);

  /// Mass % passing size x (unit: m). 0 for x <= 0, 100 at and above top_size().
  double passing(double x_m) const;
  /// Smallest size with passing(x) >= p (p in (0, 100]); the inverse of passing().
  double size_at(double passing_percent) const;
  /// Largest size in the table (unit: m): everything passes it.
  double top_size() const { return x_.back(); }
  /// Power-law exponent of the fine tail: passing ~ x^m below the smallest point.
  double tail_exponent() const { return tail_m_; }
  const std::vector<double>& sizes() const { return x_; }
  const std::vector<double>& passings() const { return p_; }

private:
  std::vector<double> x_, p_;
  double tail_m_ = 1.0;
  struct Interp;
  std::shared_ptr<const Interp> interp_;
};

/// A sqrt(2) sieve series from `top` (m) downward, the last size >= `bottom` (m),
/// returned in descending order.
std::vector<double> sqrt2_sieve_series(double top_m, double bottom_m);

/// Mass % passing each sieve size for particles of given sizes (m) and masses (kg): a particle
/// passes a sieve when its size is at most the aperture.
std::vector<double> passing_of(const std::vector<double>& sieves_m, const std::vector<double>& sizes_m,
                               const std::vector<double>& masses);

}  // namespace breaksim
