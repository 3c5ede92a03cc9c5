// F-16 model against the book (Stevens & Lewis Table 3.5-2 check case, Table 3.6-3 trim)
// and the independent reference trims of deploy/data/f16_reference_trim.json.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "f16_data.h"
#include "f16_model.h"

using namespace aar::receiver;

namespace {
nlohmann::json reference() {
  std::ifstream in(AAR_F16_REFERENCE_FILE);
  return nlohmann::json::parse(in);
}
const F16Data& data() {
  static F16Data d = load_f16_data(default_f16_data_path());
  return d;
}
const char* kNames[13] = {"VT", "alpha", "beta", "phi", "theta", "psi", "p",
                          "q",  "r",     "north", "east", "h", "pow"};
}  // namespace

TEST(F16Data, ConvertedToSIOnce) {
  // 1/1.57e-3 slug = 9295.44 kg; S = 300 ft^2 = 27.87 m^2; b = 30 ft = 9.144 m.
  EXPECT_NEAR(data().mass_kg, 636.942675 * 14.5939029, 1e-3);
  EXPECT_NEAR(data().S, 27.870912, 1e-6);
  EXPECT_NEAR(data().b, 9.144, 1e-12);
  EXPECT_NEAR(data().g, 9.805416, 1e-9);
}

TEST(F16Data, MissingFileIsRefusedWithItsName) {
  try {
    load_f16_data("/nonexistent/f16.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/f16.json"), std::string::npos);
  }
}

// GIVEN the book's check state (Table 3.5-2: xcg 0.4, VT 500 ft/s, ...)
// WHEN the derivative is evaluated with the book's rounded inertia constants
// THEN all 13 published values agree to their 7 printed significant digits.
TEST(F16Model, DerivativeMatchesTable352) {
  const auto ref = reference()["check_case_table_3_5_2"];
  std::array<double, 13> x;
  std::array<double, 4> u;
  for (int i = 0; i < 13; ++i) x[i] = ref["inputs"]["x"][i].get<double>();
  for (int i = 0; i < 4; ++i) u[i] = ref["inputs"]["u"][i].get<double>();
  F16Model m(data(), ref["inputs"]["xcg"].get<double>());
  m.set_rounded_inertia(true);
  const auto xd = book_derivative(m, x, u);
  for (int i = 0; i < 13; ++i) {
    const double pub = ref["published_xdot"][kNames[i]].get<double>();
    EXPECT_NEAR(xd[i], pub, 5e-7 * std::abs(pub)) << kNames[i];
  }
  // The exact-inertia form (what the simulation uses) differs only in p, q, r by the
  // rounding of c1..c9: the reference file's "computed_exact" values.
  m.set_rounded_inertia(false);
  const auto xe = book_derivative(m, x, u);
  for (int i = 0; i < 13; ++i) {
    const double v = ref["computed_exact"]["xdot"][kNames[i]].get<double>();
    EXPECT_NEAR(xe[i], v, 1e-9 * std::max(1.0, std::abs(v))) << kNames[i];
  }
}

// Book Table 3.6-3 (502 ft/s, sea level, xcg 0.35): throttle 0.1385, elevator -0.7588 deg,
// alpha 0.03691 rad; agreement within half a unit of the last printed digit.
TEST(F16Trim, SeaLevel502FpsMatchesBookTable363) {
  F16Model m(data(), 0.35);
  const TrimResult t = trim_level(m, 502.0 * kFt, 0.0, book_adc(0.0));
  EXPECT_NEAR(t.u.throttle, 0.1385, 0.00005);
  EXPECT_NEAR(t.u.el * kDeg, -0.7588, 0.00005 + 2e-5);
  EXPECT_NEAR(t.alpha, 0.03691, 0.000005);
  EXPECT_LT(t.residual, 1e-9);
}

TEST(F16Trim, Table363OtherCgColumns) {
  const double pub[2][4] = {{0.30, 0.1485, -1.931, 0.03936}, {0.38, 0.1325, -0.0559, 0.03544}};
  for (const auto& c : pub) {
    F16Model m(data(), c[0]);
    const TrimResult t = trim_level(m, 502.0 * kFt, 0.0, book_adc(0.0));
    EXPECT_NEAR(t.u.throttle, c[1], 0.00005) << c[0];
    EXPECT_NEAR(t.u.el * kDeg, c[2], 0.0005) << c[0];
    EXPECT_NEAR(t.alpha, c[3], 0.000005) << c[0];
  }
}

// 120 m/s, 3000 m (the paper's condition), book atmosphere: reference file values.
TEST(F16Trim, PaperCondition120mps3000mMatchesReferenceFile) {
  const auto ref = reference()["trims"];
  for (const char* key : {"b_exact_SI_120mps_3000m_xcg0.35", "b_exact_SI_120mps_3000m_xcg0.30"}) {
    const auto& c = ref[key];
    F16Model m(data(), c["inputs"]["xcg"].get<double>());
    const TrimResult t = trim_level(m, 120.0, 3000.0, book_adc(3000.0));
    EXPECT_NEAR(t.alpha, c["result"]["alpha_rad"].get<double>(), 1e-7) << key;
    EXPECT_NEAR(t.u.throttle, c["result"]["throttle"].get<double>(), 1e-7) << key;
    EXPECT_NEAR(t.u.el * kDeg, c["result"]["elevator_deg"].get<double>(), 1e-5) << key;
    EXPECT_NEAR(t.x[kPow], c["result"]["power_percent"].get<double>(), 1e-5) << key;
  }
}

// Book Table 3.6-2 sweep at sea level (printed with 3 significant digits): agreement within
// half a unit of the third digit (at least 0.0005), and with the reference file's own
// computed values (check.py, independent code) to 1e-6.
TEST(F16Trim, SpeedSweepMatchesBookTable362) {
  const auto rows = reference()["table_3_6_2_sweep_h0_xcg0.35"]["rows"];
  auto tol = [](double v) {
    return std::max(0.5 * std::pow(10.0, std::floor(std::log10(std::abs(v))) - 2), 0.0005) + 1e-12;
  };
  F16Model m(data(), 0.35);
  int n = 0;
  for (const auto& r : rows) {
    const double v = r["VT_ft_s"].get<double>();
    const TrimResult t = trim_level(m, v * kFt, 0.0, book_adc(0.0));
    const double pt = r["published_throttle"].get<double>(), pa = r["published_alpha_deg"].get<double>(),
                 pe = r["published_elevator_deg"].get<double>();
    EXPECT_NEAR(t.u.throttle, pt, tol(pt)) << v;
    EXPECT_NEAR(t.alpha * kDeg, pa, tol(pa)) << v;
    EXPECT_NEAR(t.u.el * kDeg, pe, tol(pe)) << v;
    EXPECT_NEAR(t.u.throttle, r["throttle"].get<double>(), 1e-6) << v;
    EXPECT_NEAR(t.alpha * kDeg, r["alpha_deg"].get<double>(), 1e-5) << v;
    ++n;
  }
  EXPECT_EQ(n, 16);
}
