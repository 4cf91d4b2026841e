#pragma once
/// \file The one conversion between SI (every interface) and the simulation's units.
///
/// Bullet runs in millimetres (mm, kg, s): at metre scale its convex-hull contacts are wrong
/// below about 2 mm (shared/reference/engine-notes.md). Derived units: velocity mm/s,
/// acceleration mm/s^2, density kg/mm^3, energy kg mm^2/s^2 = 1e-6 J, inertia kg mm^2.
/// Nothing outside src/sim sees simulation units.
namespace breaksim::sim::units {

inline constexpr double kLength = 1e3;                 ///< m -> mm
inline constexpr double kVelocity = kLength;           ///< m/s -> mm/s
inline constexpr double kAcceleration = kLength;       ///< m/s^2 -> mm/s^2
inline constexpr double kEnergy = kLength * kLength;   ///< J -> kg mm^2/s^2
inline constexpr double kInertia = kLength * kLength;  ///< kg m^2 -> kg mm^2

inline double length_to_sim(double m) { return m * kLength; }
inline double length_to_si(double mm) { return mm / kLength; }
inline double velocity_to_sim(double m_per_s) { return m_per_s * kVelocity; }
inline double velocity_to_si(double mm_per_s) { return mm_per_s / kVelocity; }
inline double energy_to_si(double sim) { return sim / kEnergy; }
inline double inertia_to_sim(double kg_m2) { return kg_m2 * kInertia; }

}  // namespace breaksim::sim::units
