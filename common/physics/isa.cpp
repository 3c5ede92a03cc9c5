#include "aar/physics/isa.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace aar::physics {

IsaState isa(double h) {
  if (!(h >= -500.0 && h <= 20000.0)) {
    throw std::domain_error("ISA: altitude " + std::to_string(h) +
                            " m is outside the model's range [-500, 20000] m");
  }
  constexpr double T0 = 288.15, p0 = 101325.0, L = -0.0065, h11 = 11000.0;
  constexpr double T11 = T0 + L * h11;  // 216.65 K
  double T, p;
  if (h <= h11) {
    T = T0 + L * h;
    p = p0 * std::pow(T / T0, -kGravity / (L * kGasConstant));
  } else {
    const double p11 = p0 * std::pow(T11 / T0, -kGravity / (L * kGasConstant));
    T = T11;
    p = p11 * std::exp(-kGravity * (h - h11) / (kGasConstant * T11));
  }
  return {T, p, p / (kGasConstant * T), std::sqrt(kGamma * kGasConstant * T)};
}

double dynamic_viscosity(double T) {
  // Sutherland: mu = beta T^1.5 / (T + S), beta = 1.458e-6 kg/(m s K^0.5), S = 110.4 K.
  return 1.458e-6 * std::pow(T, 1.5) / (T + 110.4);
}

}  // namespace aar::physics
