// Tests of the Tavares model library against values computed independently of this code
// (tests/model/reference_values.py: mpmath at 50 digits, straight from the paper's equations
// as read in model-notes.md) and against the model's invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "model/tavares.hpp"

namespace breaksim::model {
namespace {

Material copper() {
  Material m;
  m.name = "copper_ore";
  m.gamma = 5;
  m.sigma2 = 0.638;
  m.A = 67.71;
  m.b_prime = 0.0294;
  m.E_inf = 213.5;
  m.d0 = 8.073e-3;
  m.phi = 1.219;
  m.emax_ratio = 4;
  m.alpha = {0.51, 1.07, 1.01, 1.08, 1.01, 1.03, 1.03};
  m.beta = {11.95, 13.87, 8.09, 3.03, 0.53, 0.36, 0.30};
  m.density = 2930;
  m.youngs_modulus = 5.22e10;
  m.poisson_ratio = 0.25;
  return m;
}
Material limestone() {
  Material m;
  m.name = "limestone";
  m.gamma = 5.4;
  m.sigma2 = 0.642;
  m.A = 53.3;
  m.b_prime = 0.033;
  m.E_inf = 7;
  m.d0 = 0.1;
  m.phi = 0.8;
  m.emax_ratio = 4;
  m.alpha = {0.19, 0.56, 0.78, 1.12, 1.17, 1.43, 1.92};
  m.beta = {7.78, 7.51, 5.55, 3.01, 0.54, 0.40, 0.42};
  m.density = 2710;
  m.youngs_modulus = 3.5e10;
  m.poisson_ratio = 0.25;
  return m;
}
constexpr double L = 5.47e-3;

// Columns: E, P0, E50b exact, E50b literal, t10 exact, t10 literal, t1.2 ... t75 (at exact t10).
using Row = std::array<double, 13>;
const std::vector<Row> kCopper = {
    {50.057240522988069, 0.0014078217648690947, 42.612552796710967, 43.444001946211928, 2.2985375493415314, 2.2552881632806662,
     53.160559115996982, 24.606863489565664, 16.794214947248487, 5.3703087121662042, 1.1753528730026294, 0.73298732002534035,
     0.61006429508786576},
    {139.15912865390683, 0.048984320571827966, 109.81678234097129, 115.51412201485778, 2.4761578047510825, 2.3561804242566796,
     54.875611854917053, 26.344349898537471, 17.992709136574833, 5.8088753778698791, 1.2676627932261826, 0.79185962274371206,
     0.65910003978001715},
    {278.31825730781366, 0.24177156285118887, 198.99827439243436, 218.52941122792408, 2.7276855663136466, 2.4884362093440317,
     57.148978390721393, 28.750552696776685, 19.665065043889176, 6.4314244527152602, 1.3986304827327561, 0.87556158016146509,
     0.72882603567231066},
    {556.63651461562732, 0.64063842199037514, 327.07102264062134, 383.38945369854488, 3.3045325266323906, 2.829408398479686,
     61.783810488628816, 34.028878117385421, 23.391882394254282, 7.863555875578121, 1.7000322954929797, 1.068894654736064,
     0.88991895326418923},
    {1113.2730292312546, 0.95868110746293631, 430.74975277821413, 534.07179934395189, 4.9542906526941014, 4.0249679380546183,
     71.874670049809934, 47.341337347887949, 33.247364673760933, 11.964545003449756, 2.5694099894812403, 1.6311212511864118,
     1.3587145978249253},
    {1669.909543846882, 0.99906771914776586, 444.97682226934702, 556.11725303925615, 7.0732269650756561, 5.7213362990034064,
     80.551679852784006, 60.956535680444839, 44.289520063824685, 17.178844900670587, 3.7007677122822308, 2.3708084510793146,
     1.9762163016324403},
};
const std::vector<Row> kLimestone = {
    {7.0653090327030977, 0.001451346948735322, 6.0090509208713441, 6.1261896149642983, 2.0284682348868715, 1.9904154394341565,
     74.088876595006151, 36.786337366248839, 18.591461677486976, 4.1275178593303444, 0.53662609131378438, 0.12781754202577272,
     0.017252101673167958},
    {19.641559110914611, 0.049510414524689324, 15.48135079008147, 16.283510702167499, 2.1854882671303709, 2.0799557937285664,
     75.023730842512486, 38.217365760612023, 19.643502145469619, 4.4794530357879562, 0.58577192772298359, 0.14227842759252918,
     0.019919417333889426},
    {39.283118221829223, 0.24245438200110943, 28.047468585289595, 30.795939788962457, 2.4074408703912318, 2.1970754836629284,
     76.240400370830596, 40.140790649747449, 21.089953631672306, 4.980128689141723, 0.65632689004316274, 0.16351434270867716,
     0.024005172034866126},
    {78.566236443658446, 0.64021817448796517, 46.099848226802041, 54.02480201820705, 2.9148911008553804, 2.497494559121108,
     78.652162818319234, 44.166809712537876, 24.238650603496304, 6.1363710184936265, 0.82198900984885143, 0.21534555956444829,
     0.034725745771417215},
    {157.13247288731689, 0.9581997497278157, 60.767919045624426, 75.335111540087631, 4.3594845890175808, 3.545267264279014,
     83.681663049437572, 53.566117917527172, 32.247225518596655, 9.4830621010381221, 1.321286169529018, 0.38494471057774395,
     0.075640834501623486},
    {235.69870933097534, 0.99903660687640609, 62.804357285978622, 78.490263844185893, 6.2085946978822101, 5.0285394707355434,
     87.907589953735039, 62.685920938456563, 40.975479726352075, 13.811350932462602, 2.0078646515250242, 0.64260565146237296,
     0.15023998839597893},
};

void check_rows(const Material& m, const std::vector<Row>& rows) {
  for (const Row& r : rows) {
    const double E = r[0];
    SCOPED_TRACE(m.name + " at E = " + std::to_string(E));
    EXPECT_NEAR(breakage_probability(m, L, E), r[1], 1e-12 * std::max(r[1], 1e-3));
    EXPECT_NEAR(energy_at_probability(m, L, r[1]), E, 1e-9 * E);
    EXPECT_NEAR(e50b(m, L, E, E50bReading::Exact), r[2], 1e-10 * r[2]);
    EXPECT_NEAR(e50b(m, L, E, E50bReading::LiteralEq7), r[3], 1e-10 * r[3]);
    const double t = t10(m, L, E);
    EXPECT_NEAR(t, r[4], 1e-10 * r[4]);
    EXPECT_NEAR(t10(m, L, E, E50bReading::LiteralEq7), r[5], 1e-10 * r[5]);
    for (size_t i = 0; i < 7; ++i) EXPECT_NEAR(tn(m, t, i), r[6 + i], 1e-9 * r[6 + i]) << "t" << kTnSizes[i];
  }
}

TEST(Tavares, E50AtPaperSize) {
  // model-notes.md check values.
  EXPECT_NEAR(e50(copper(), L), 556.63651461562732, 1e-10);
  EXPECT_NEAR(e50(limestone(), L), 78.566236443658446, 1e-11);
  EXPECT_NEAR(emax(copper(), L), 4 * 556.63651461562732, 1e-9);
}

TEST(Tavares, CopperOreAgainstReference) { check_rows(copper(), kCopper); }
TEST(Tavares, LimestoneAgainstReference) { check_rows(limestone(), kLimestone); }

TEST(Tavares, ProbabilityInvariants) {
  for (const Material& m : {copper(), limestone()}) {
    const double Emax = emax(m, L);
    EXPECT_EQ(breakage_probability(m, L, 0.0), 0.0);
    EXPECT_EQ(breakage_probability(m, L, Emax), 1.0);
    double prev = 0;
    for (int k = 1; k < 1000; ++k) {
      const double P = breakage_probability(m, L, Emax * k / 1000.0);
      EXPECT_GE(P, prev);
      prev = P;
    }
    EXPECT_GT(prev, 0.999999);
    // Round trip P -> E -> P.
    for (double P = 1e-6; P < 1; P += 0.0137) {
      EXPECT_NEAR(breakage_probability(m, L, energy_at_probability(m, L, P)), P, 1e-12);
    }
  }
}

TEST(Tavares, DamageRootSatisfiesEquation4) {
  for (double g : {5.0, 5.4, 1.0, 20.0}) {
    double prev = -1;
    for (int k = 0; k <= 999; ++k) {
      const double r = k / 1000.0;
      const double D = damage(g, r);
      ASSERT_GE(D, 0.0);
      ASSERT_LE(D, 1.0);
      // eq. 4 as printed: D = [2g/(2g - 5D + 5) r]^(2g/5)
      const double rhs = std::pow(2 * g / (2 * g - 5 * D + 5) * r, 2 * g / 5);
      EXPECT_NEAR(D, rhs, 1e-12) << "gamma " << g << " r " << r;
      EXPECT_GT(D, prev);
      prev = D;
    }
  }
  EXPECT_EQ(damage(5, 0.0), 0.0);
  EXPECT_EQ(damage(5, 1.0), 1.0);
}

TEST(Tavares, ImpactBreaksOrDamages) {
  const auto below = apply_impact(5.0, 100.0, 60.0);
  EXPECT_FALSE(below.broke);
  EXPECT_NEAR(below.threshold, 100.0 * (1 - damage(5.0, 0.6)), 1e-12);
  const auto above = apply_impact(5.0, 100.0, 100.5);
  EXPECT_TRUE(above.broke);
}

TEST(Tavares, ImpactsToFailure) {
  EXPECT_EQ(impacts_to_failure(5.0, 100.0, 100.5, 10), 1);  // above E0: the first event breaks
  EXPECT_EQ(impacts_to_failure(5.0, 100.0, 1e-6, 10), 11);  // negligible damage: not within 10
  // At half of E0 the threshold falls below the event energy after a few events: the count is
  // the first n whose threshold E_{n-1} is below Ek, and at most one event breaks.
  const int n = impacts_to_failure(5.0, 100.0, 50.0, 1000);
  ASSERT_GT(n, 1);
  ASSERT_LE(n, 1000);
  double En = 100.0;
  for (int k = 1; k < n; ++k) {
    EXPECT_LE(50.0, En) << "event " << k << " should not break";
    En = apply_impact(5.0, En, 50.0).threshold;
  }
  EXPECT_GT(50.0, En);
  // More energy per event never needs more events.
  EXPECT_LE(impacts_to_failure(5.0, 100.0, 70.0, 1000), n);
}

TEST(Tavares, TnDecreasingInNIncreasingInEnergy) {
  for (const Material& m : {copper(), limestone()}) {
    std::array<double, 7> prev{};
    for (double P = 0.001; P < 0.9999; P += 0.01) {
      const double E = energy_at_probability(m, L, P);
      const double t = t10(m, L, E);
      const auto tt = tn_all(m, t);
      for (size_t i = 0; i + 1 < 7; ++i) EXPECT_GT(tt[i], tt[i + 1]);
      EXPECT_GT(tt[3], t);  // t4 > t10 > t25
      EXPECT_LT(tt[4], t);
      for (size_t i = 0; i < 7; ++i) EXPECT_GT(tt[i], prev[i]);
      prev = tt;
    }
  }
}

TEST(Tavares, ProgenyDistributionMonotoneAndComplete) {
  for (const Material& m : {copper(), limestone()}) {
    for (double t : {1.0, 2.3, 5.0, 20.0, 60.0}) {
      const SizeDistribution d = progeny_distribution(m, L, std::min(t, m.A * 0.999));
      EXPECT_DOUBLE_EQ(d.passing(L), 100.0);
      EXPECT_NEAR(d.passing(L / 10), std::min(t, m.A * 0.999), 1e-9);
      double prev = 0;
      for (int k = 0; k <= 600; ++k) {
        const double x = L * std::pow(10.0, -4.0 + k / 150.0);
        const double p = d.passing(x);
        EXPECT_GE(p, prev - 1e-12) << "x " << x;  // flat segments may wobble by one ulp
        EXPECT_LE(p, 100.0);
        prev = p;
      }
      // Power-law tail below L/75: log-log slope constant.
      const double s1 = std::log(d.passing(L / 100) / d.passing(L / 200)) / std::log(2.0);
      const double s2 = std::log(d.passing(L / 400) / d.passing(L / 800)) / std::log(2.0);
      EXPECT_NEAR(s1, s2, 1e-9);
      // Inverse.
      for (double p : {0.5, 3.0, 30.0, 90.0}) EXPECT_NEAR(d.passing(d.size_at(p)), p, 1e-9 * p);
    }
  }
}

TEST(Tavares, GaudinSchuhmann) {
  const double t = 5.0;
  const SizeDistribution d = progeny_distribution(copper(), L, t, ProgenyModel::GaudinSchuhmann);
  const double m = gaudin_schuhmann_exponent(t);
  EXPECT_NEAR(m, std::log10(20.0), 1e-15);
  EXPECT_NEAR(d.passing(L), 100.0, 1e-12);
  EXPECT_NEAR(d.passing(L / 10), t, 1e-12);
  for (double x : {L / 3, L / 30, L / 300}) EXPECT_NEAR(d.passing(x), t * std::pow(x / (0.1 * L), m), 1e-9);
}

// Kolmogorov-Smirnov test of sampled fracture energies against P0 (fixed seed, 1e5 samples).
// Critical value at alpha = 0.001: 1.949 / sqrt(n).
TEST(Tavares, SampledFractureEnergiesFollowP0) {
  for (const Material& m : {copper(), limestone()}) {
    Rng rng(12345);
    const int n = 100000;
    std::vector<double> e(n);
    for (double& x : e) x = sample_fracture_energy(m, L, rng);
    std::sort(e.begin(), e.end());
    double D = 0;
    for (int i = 0; i < n; ++i) {
      const double F = breakage_probability(m, L, e[i]);
      D = std::max({D, F - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - F});
    }
    EXPECT_LT(D, 1.949 / std::sqrt(n)) << m.name;
    EXPECT_GT(e.front(), 0.0);
    EXPECT_LT(e.back(), emax(m, L));
  }
  // The same seed gives the same sequence.
  Rng a(7), b(7);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(sample_fracture_energy(copper(), L, a), sample_fracture_energy(copper(), L, b));
}

}  // namespace
}  // namespace breaksim::model

namespace breaksim::model {
namespace {
// Far in the lower tail P0(Ek) rounds below 1e-16 (P - 1 == -1): E50b used to overflow in
// erf_inv there (a 1 J/kg impact on a 1 mm copper-ore particle). It stays finite, below Ek,
// increasing in Ek, and continuous where the tail formula takes over.
TEST(Tavares, E50bFiniteFarInTheLowerTail) {
  const Material m = copper();
  const double size = 1e-3;
  double prev = 0.0;
  for (double E : {1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
    for (E50bReading r : {E50bReading::Exact, E50bReading::LiteralEq7}) {
      const double x = e50b(m, size, E, r);
      EXPECT_TRUE(std::isfinite(x)) << E;
      EXPECT_GT(x, 0.0) << E;
      EXPECT_TRUE(std::isfinite(t10(m, size, E, r))) << E;
    }
    const double x = e50b(m, size, E);
    EXPECT_LT(x, E) << E;  // the median of energies below Ek
    EXPECT_GT(x, prev) << E;
    prev = x;
  }
  // Continuity across the switch: find the energy where P - 1 stops rounding to -1 and compare
  // both sides. Just above it P = (1 + erf(z)) / 2 keeps about one significant digit (the
  // cancellation the tail formula avoids), which moves E50b by under 1 %.
  double lo = 0.1, hi = 50.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    (breakage_probability(m, size, mid) - 1.0 > -1.0 ? hi : lo) = mid;
  }
  EXPECT_NEAR(e50b(m, size, lo) / e50b(m, size, hi), 1.0, 1e-2);
}
}  // namespace
}  // namespace breaksim::model
