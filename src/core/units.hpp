#pragma once
/// \file Quantities with unit suffixes, parsed to SI.
///
/// "5.47mm", "5.47 mm", "445.3J/kg" and a bare "0.00547" (taken as SI) are accepted.
#include <string>
#include <string_view>
#include <vector>

namespace breaksim {

/// Physical dimension of a quantity; each has its SI unit and accepted suffixes.
enum class Dimension {
  Length,          ///< m; suffixes m, cm, mm, um
  SpecificEnergy,  ///< J/kg; suffixes J/kg, kJ/kg
  Density,         ///< kg/m^3; suffixes kg/m3, kg/m^3, g/cm3, g/cm^3
  Pressure,        ///< Pa; suffixes Pa, kPa, MPa, GPa, N/m2, N/m^2
  Time,            ///< s; suffixes s, ms, us
  Velocity,        ///< m/s; suffixes m/s, mm/s
  Acceleration,    ///< m/s^2; suffixes m/s2, m/s^2
  Dimensionless,   ///< no suffix accepted
};

/// Name of the SI unit of a dimension, e.g. "m" or "J/kg".
std::string si_unit(Dimension d);

/// Parses a number with an optional unit suffix and returns it in SI units.
/// A bare number is taken as SI. Throws InputError naming `what` on a malformed number or a
/// suffix that does not belong to the dimension.
double parse_quantity(std::string_view text, Dimension d, std::string_view what);

/// Parses a comma-separated list of quantities (each may carry its own suffix).
/// Throws InputError on an empty list or an empty item.
std::vector<double> parse_quantity_list(std::string_view text, Dimension d, std::string_view what);

}  // namespace breaksim
