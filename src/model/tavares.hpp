#pragma once
/// \file The Tavares breakage model (equations of the reference paper, read as in
/// shared/reference/model-notes.md). Pure functions: no I/O, no engine types. SI units:
/// sizes in m, specific energies in J/kg, t values in mass % passing.
#include <array>
#include <cstdint>

#include "core/enum_names.hpp"
#include "core/random.hpp"
#include "core/size_distribution.hpp"
#include "model/material.hpp"

namespace breaksim::model {

/// How E50b (eq. 7) is read.
enum class E50bReading {
  Exact,       ///< median of the fracture energies that break at Ek, mapped back from E* to E (default)
  LiteralEq7,  ///< eq. 7 as printed (with sqrt(2 sigma^2)): the median in E*, not mapped back
};

/// Which progeny size distribution is used.
enum class ProgenyModel {
  IncompleteBeta,   ///< t_n from eq. 9 joined by PCHIP in log-log, power-law tail (default)
  GaudinSchuhmann,  ///< eq. 8 with exponent m = log10(100 / t10)
};

/// Names in scene files, options and outputs.
inline constexpr std::array<EnumName<E50bReading>, 2> kE50bReadingNames{
    {{E50bReading::Exact, "exact"}, {E50bReading::LiteralEq7, "literal"}}};
inline constexpr std::array<EnumName<ProgenyModel>, 2> kProgenyModelNames{
    {{ProgenyModel::IncompleteBeta, "beta"}, {ProgenyModel::GaudinSchuhmann, "gaudin"}}};

/// Random generator used for every sampled quantity (core/random.hpp: std::mt19937_64, whose
/// sequence the C++ standard fixes) and its uniform draw in (0, 1).
using breaksim::Rng;
using breaksim::uniform_open01;

/// E50(L) = E_inf [1 + (d0/L)^phi] (eq. 3). L: representative size (m), > 0. Returns J/kg.
double e50(const Material& m, double L);
/// Upper truncation E_max = (E_max/E_50) E50(L) (eq. 2). Returns J/kg.
double emax(const Material& m, double L);
/// Breakage probability P0(E) (eqs. 1-2), 0 for E <= 0, 1 for E >= E_max. E in J/kg.
double breakage_probability(const Material& m, double L, double E);
/// Inverse of P0: the energy (J/kg) at which a fraction P in (0, 1) of particles breaks.
double energy_at_probability(const Material& m, double L, double P);
/// Fracture energy (J/kg) of a particle at uniform variate u in (0, 1): P0^-1(u).
double fracture_energy_from_uniform(const Material& m, double L, double u);
/// Samples one particle's fracture energy (J/kg) from P0, consuming one variate of `rng`.
double sample_fracture_energy(const Material& m, double L, Rng& rng);

/// Damage D* of one stressing event (eq. 4), solved exactly: the unique root in [0, 1] of
/// D^(5/(2 gamma)) (2 gamma + 5 - 5 D) = 2 gamma r, with r = Ek / E_{n-1} in [0, 1].
double damage(double gamma, double r);

/// Result of one stressing event on a particle.
struct ImpactOutcome {
  bool broke = false;      ///< Ek > E_{n-1}: the particle breaks
  double damage = 0.0;     ///< D* of this event (eq. 4); 1 when it broke
  double threshold = 0.0;  ///< E_n = E_{n-1} (1 - D*) (eq. 5) (unit: J/kg); unchanged on breakage
};
/// Applies one event of specific energy Ek (J/kg) to a particle whose current fracture energy is
/// `threshold` (J/kg): breakage if Ek > threshold, otherwise damage (eqs. 4-5).
ImpactOutcome apply_impact(double gamma, double threshold, double Ek);
/// Number of equal events of specific energy Ek (J/kg) that break a particle of initial fracture
/// energy E0 (J/kg): eqs. 4-5 applied until an event exceeds the threshold. Returns
/// max_impacts + 1 if it has not broken after max_impacts events.
int impacts_to_failure(double gamma, double E0, double Ek, int max_impacts);

/// E50b (eq. 7): median fracture energy (J/kg) of the particles that break at Ek (J/kg), Ek > 0.
double e50b(const Material& m, double L, double Ek, E50bReading reading = E50bReading::Exact);
/// t10 = A [1 - exp(-b' Ek / E50b)] (eq. 6), mass %.
double t10(const Material& m, double L, double Ek, E50bReading reading = E50bReading::Exact);
/// t_n = 100 I_{t10/100}(alpha_n, beta_n) (eq. 9) for kTnSizes[i], mass %. t10 in mass %.
double tn(const Material& m, double t10_percent, size_t i);
/// All t_n of kTnSizes at once.
std::array<double, 7> tn_all(const Material& m, double t10_percent);
/// Gaudin-Schuhmann exponent m = log10(100 / t10) (eq. 8 with P(L) = 100 %).
double gaudin_schuhmann_exponent(double t10_percent);

/// Cumulative progeny distribution of a parent of size L (m) broken to `t10` (mass %):
/// incomplete beta (points L, L/n, L/10, power law below L/75) or Gaudin-Schuhmann.
SizeDistribution progeny_distribution(const Material& m, double L, double t10_percent,
                                      ProgenyModel model = ProgenyModel::IncompleteBeta);

}  // namespace breaksim::model
