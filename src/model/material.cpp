#include "model/material.hpp"

#include <cmath>
#include <sstream>

namespace breaksim::model {
namespace {
bool bad(double v) { return !std::isfinite(v); }
}  // namespace

std::string validate(const Material& m) {
  auto positive = [](const char* key, double v) -> std::string {
    if (bad(v) || !(v > 0)) return std::string(key) + ": must be positive and finite";
    return {};
  };
  for (auto [key, v] : {std::pair{"gamma", m.gamma},
                        {"sigma2", m.sigma2},
                        {"b_prime", m.b_prime},
                        {"E_inf", m.E_inf},
                        {"d0", m.d0},
                        {"density", m.density},
                        {"youngs_modulus", m.youngs_modulus}}) {
    if (auto e = positive(key, v); !e.empty()) return e;
  }
  if (bad(m.A) || !(m.A > 0 && m.A <= 100)) return "A: must be in (0, 100] (mass %)";
  if (bad(m.phi)) return "phi: must be finite";
  if (bad(m.emax_ratio) || !(m.emax_ratio > 1)) return "emax_ratio: must be greater than 1";
  if (bad(m.poisson_ratio) || m.poisson_ratio < 0 || m.poisson_ratio >= 0.5) return "poisson_ratio: must be in [0, 0.5)";
  for (size_t i = 0; i < kTnSizes.size(); ++i) {
    std::ostringstream k;
    k << "t" << kTnSizes[i];
    if (bad(m.alpha[i]) || !(m.alpha[i] > 0)) return k.str() + ".alpha: must be positive";
    if (bad(m.beta[i]) || !(m.beta[i] > 0)) return k.str() + ".beta: must be positive";
  }
  return {};
}

}  // namespace breaksim::model
