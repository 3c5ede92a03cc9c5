// ISA (common/physics/isa.cpp) against the U.S. Standard Atmosphere 1976 tables
// (NOAA/NASA/USAF 1976, geopotential altitude; layer base pressures 101325, 22632.06,
// 5474.889 Pa) and the paper's Table 1 (3000 m: 0.909 kg/m^3).
#include <aar/physics/isa.h>
#include <gtest/gtest.h>

#include <stdexcept>

using aar::physics::isa;

TEST(Isa, SeaLevelMatchesUs1976) {
  const auto s = isa(0.0);
  EXPECT_NEAR(s.temperature, 288.15, 1e-9);
  EXPECT_NEAR(s.pressure, 101325.0, 1e-6);
  EXPECT_NEAR(s.density, 1.2250, 5e-5);
  EXPECT_NEAR(s.speed_of_sound, 340.294, 1e-3);
}

TEST(Isa, ThreeKilometresGivesPaperDensity) {
  const auto s = isa(3000.0);
  EXPECT_NEAR(s.temperature, 268.65, 1e-9);   // 288.15 - 6.5 * 3
  EXPECT_NEAR(s.pressure, 70108.5, 1.0);      // US 1976: 7.0109e4 Pa
  EXPECT_NEAR(s.density, 0.90912, 5e-5);      // US 1976: 9.0912e-1 kg/m^3
  EXPECT_NEAR(s.density, 0.909, 5e-4);        // paper Table 1
  EXPECT_NEAR(s.speed_of_sound, 328.578, 2e-3);
}

TEST(Isa, TropopauseMatchesUs1976) {
  const auto s = isa(11000.0);
  EXPECT_NEAR(s.temperature, 216.65, 1e-9);
  EXPECT_NEAR(s.pressure, 22632.06, 0.1);
  EXPECT_NEAR(s.density, 0.36392, 5e-5);
  EXPECT_NEAR(s.speed_of_sound, 295.070, 2e-3);
}

TEST(Isa, StratosphereIsothermalMatchesUs1976) {
  const auto s15 = isa(15000.0);
  EXPECT_NEAR(s15.temperature, 216.65, 1e-9);
  EXPECT_NEAR(s15.pressure, 12044.6, 1.0);  // US 1976: 1.2045e4 Pa
  EXPECT_NEAR(s15.density, 0.19367, 5e-5);
  const auto s20 = isa(20000.0);
  EXPECT_NEAR(s20.pressure, 5474.889, 0.05);  // US 1976 base pressure of layer 2
  EXPECT_NEAR(s20.density, 0.088035, 5e-6);
}

TEST(Isa, RefusesAltitudesOutsideItsRange) {
  EXPECT_THROW(isa(20001.0), std::domain_error);
  EXPECT_THROW(isa(-600.0), std::domain_error);
  EXPECT_NO_THROW(isa(-500.0));
}

TEST(Isa, SutherlandViscosityMatchesUs1976) {
  // US 1976 sea-level dynamic viscosity 1.7894e-5 Pa s.
  EXPECT_NEAR(aar::physics::dynamic_viscosity(288.15), 1.7894e-5, 5e-9);
}
