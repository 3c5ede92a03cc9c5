#pragma once
// International Standard Atmosphere (ISO 2533 / U.S. Standard Atmosphere 1976),
// geopotential altitude, troposphere (lapse -6.5 K/km) and lower stratosphere
// (isothermal 216.65 K from 11 km to 20 km). Valid for 0 <= h <= 20000 m; throws
// std::domain_error outside [-500, 20000] m.
namespace aar::physics {

struct IsaState {
  double temperature;     // [K]
  double pressure;        // [Pa]
  double density;         // [kg/m^3]
  double speed_of_sound;  // [m/s]
};

constexpr double kGravity = 9.80665;     // [m/s^2] standard gravity
constexpr double kGasConstant = 287.05287;  // [J/(kg K)] dry air (US 1976)
constexpr double kGamma = 1.4;           // ratio of specific heats

IsaState isa(double altitude_m);

/// Dynamic viscosity by Sutherland's law (US 1976), [Pa s].
double dynamic_viscosity(double temperature_k);

}  // namespace aar::physics
