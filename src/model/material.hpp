#pragma once
/// \file Material description for the Tavares breakage model (Table 1 of the reference paper).
#include <array>
#include <string>

namespace breaksim::model {

/// Sizes n of the t_n points of the incomplete-beta progeny model (t_n: mass % passing L/n).
inline constexpr std::array<double, 7> kTnSizes = {1.2, 1.5, 2.0, 4.0, 25.0, 50.0, 75.0};

/// Read-only material parameters, SI units. Field names follow Table 1 of the paper.
struct Material {
  std::string name;               ///< preset or file name, for reports
  double gamma = 0.0;             ///< damage accumulation coefficient gamma (eq. 4), dimensionless, > 0
  double sigma2 = 0.0;            ///< variance of ln E* (eq. 1), dimensionless, > 0
  double A = 0.0;                 ///< maximum t10 (eq. 6), mass %, in (0, 100]
  double b_prime = 0.0;           ///< b' (eq. 6), dimensionless, > 0
  double E_inf = 0.0;             ///< E_inf (eq. 3) (unit: J/kg), > 0
  double d0 = 0.0;                ///< d_0 (eq. 3) (unit: m), > 0
  double phi = 0.0;               ///< phi (eq. 3), dimensionless
  double emax_ratio = 0.0;        ///< E_max / E_50 (eq. 2), dimensionless, > 1
  std::array<double, 7> alpha{};  ///< alpha_n for n in kTnSizes (eq. 9), > 0
  std::array<double, 7> beta{};   ///< beta_n for n in kTnSizes (eq. 9), > 0
  double density = 0.0;           ///< (unit: kg/m^3), > 0
  double youngs_modulus = 0.0;    ///< Y (unit: Pa), > 0
  double poisson_ratio = 0.0;     ///< nu, dimensionless, in [0, 0.5)
};

/// Returns an empty string if every parameter is in range, else "<key>: <what is wrong>".
std::string validate(const Material& m);

}  // namespace breaksim::model
