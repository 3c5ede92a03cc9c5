// The drogue's motion in MIL-F-8785C turbulence, free of any receiver: the 20-link model
// flown through the atmosphere model's frozen Dryden field (Table 1 condition, 3000 m,
// light = 1e-2 and moderate = 1e-3) against an independent linear estimate: the drogue's
// lateral and vertical modes as second-order systems driven by the gusts (the vertical
// one by the vertical and the along-track gust),
//   Y(s) / V_g(s) = G w_n^2 / (s^2 + 2 zeta w_n s + w_n^2),
// with G the static displacement per m/s of steady wind (from the model's equilibrium),
// w_n and zeta from a free release (from the model's dynamics), and the gust spectra the
// Dryden forms of MIL-F-8785C in time, Phi(w) = Phi(Omega) / V. The variance of y is then
// the integral of G^2 |H(jw)|^2 Phi_v(w) over w (one-sided spectra); z adds
// G_u^2 |H|^2 Phi_u (u and w independent). Flown twice: the field on the drogue and every
// link, and on the drogue alone.
// Why it matters: it is the size of the drogue's own random motion at the terminal time,
// which bounds what a fixed aim (Strategy 1) can reach (README, Table 2 with the F-16).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "atmosphere_model.h"
#include "aar/physics/isa.h"
#include "hose_model.h"

using aar::atmosphere::AtmosphereConfig;
using aar::atmosphere::AtmosphereModel;
using aar::atmosphere::TankerPose;
using aar::atmosphere::TurbulenceLevel;
using aar::tanker::FlightCondition;
using aar::tanker::HoseInputs;
using aar::tanker::HoseModel;
using aar::tanker::HoseParams;
using Eigen::Vector3d;

namespace {
constexpr double kV = 120.0, kH = 3000.0, kL = 533.4;

FlightCondition table1() {
  FlightCondition c;
  c.speed_mps = kV;
  c.density_kgpm3 = 0.909;
  c.viscosity_pas = aar::physics::dynamic_viscosity(aar::physics::isa(kH).temperature);
  return c;
}

// The drogue's wind law the turbulence test flies (both, one after the other).
aar::tanker::DrogueWindForce g_law = aar::tanker::DrogueWindForce::RelativeWind;
HoseParams law_params() {
  HoseParams p;
  p.drogue_wind_force = g_law;
  return p;
}

// Where the field acts: on the drogue and every link, or on the drogue alone.
enum class Paths { All, DrogueOnly };

// Static drogue displacement per m/s of steady wind along `axis` (tanker axes).
double static_gain(int axis, Paths paths = Paths::All, int wind_axis = -1) {
  HoseModel m(law_params(), table1(), Vector3d::Zero());
  HoseInputs still, windy;
  Vector3d w = Vector3d::Zero();
  w[wind_axis < 0 ? axis : wind_axis] = 0.5;
  if (paths == Paths::All) {
    windy.wind_T = {w};
  } else {
    windy.drogue_wind_T = w;
  }
  const double d = m.positions(m.equilibrium(windy)).back()[axis] - m.positions(m.equilibrium(still)).back()[axis];
  return d / 0.5;
}

struct Mode {
  double wn = 0, zeta = 0;
};

// Free release from the equilibrium under a 60 N force along `axis`: period from the zero
// crossings, damping from the logarithmic decrement of the first two peaks.
Mode release(int axis) {
  HoseModel m(law_params(), table1(), Vector3d::Zero(), 1e-6, 1e-8);
  HoseInputs push;
  push.drogue_force_T[axis] = 60.0;
  const double eq = m.positions(m.equilibrium(HoseInputs{})).back()[axis];
  m.set_state(m.equilibrium(push), 0.0);
  std::vector<double> t, y;
  for (int k = 0; k < 3000; ++k) {
    m.advance((k + 1) * 0.01, HoseInputs{});
    t.push_back((k + 1) * 0.01);
    y.push_back(m.positions(m.state()).back()[axis] - eq);
  }
  std::vector<double> cross, peaks;
  for (size_t i = 1; i < y.size(); ++i)
    if ((y[i - 1] < 0) != (y[i] < 0)) cross.push_back(t[i - 1] + 0.01 * (-y[i - 1]) / (y[i] - y[i - 1]));
  for (size_t i = 1; i + 1 < y.size(); ++i)
    if (std::abs(y[i]) > std::abs(y[i - 1]) && std::abs(y[i]) >= std::abs(y[i + 1])) peaks.push_back(std::abs(y[i]));
  Mode md;
  if (cross.size() < 3 || peaks.size() < 3) return md;
  const double period = 2.0 * (cross.back() - cross.front()) / (cross.size() - 1);
  const double delta = std::log(peaks[0] / peaks[2]);  // one full period apart
  md.zeta = delta / std::sqrt(4 * M_PI * M_PI + delta * delta);
  md.wn = 2 * M_PI / period / std::sqrt(1 - md.zeta * md.zeta);
  return md;
}

// Linear estimate of the RMS displacement: integral over w of G^2 |H|^2 Phi(w), Dryden
// transverse spectrum (v and w have the same form), one-sided.
// `axial_gain` adds the along-track gust u through the same mode, with the Dryden
// longitudinal spectrum Phi_u(Omega) = sigma^2 (2 L / pi) / (1 + (L Omega)^2): the drogue's
// vertical position responds to an axial force too (its drag pulls the hose straighter).
double linear_rms(double sigma, double gain, const Mode& md, double axial_gain = 0.0) {
  double var = 0.0;
  const double dw = 1e-4;
  for (double w = dw / 2; w < 60.0; w += dw) {
    const double om = w / kV;  // spatial frequency [rad/m]
    const double x = kL * om;
    const double phi = sigma * sigma * kL / M_PI * (1 + 3 * x * x) / ((1 + x * x) * (1 + x * x)) / kV;
    const double phi_u = sigma * sigma * 2 * kL / M_PI / (1 + x * x) / kV;
    const double re = md.wn * md.wn - w * w, im = 2 * md.zeta * md.wn * w;
    const double h2 = std::pow(md.wn, 4) / (re * re + im * im);
    var += (gain * gain * phi + axial_gain * axial_gain * phi_u) * h2 * dw;
  }
  return std::sqrt(var);
}

struct Flown {
  double rms_y = 0, rms_z = 0, max_r = 0;
  double within_rc = 0;  // fraction of the time within R_C = 0.2 m of the mean position
};

// The model flown through the frozen field for `seconds` after a 30 s settle, tanker at
// 120 m/s north, winds at the drogue and every node as the atmosphere service gives them.
Flown fly(TurbulenceLevel level, uint64_t seed, double seconds, Paths paths = Paths::All) {
  AtmosphereConfig ac;
  ac.level = level;
  ac.seed = seed;
  ac.rates = false;
  ac.wake.enabled = false;
  ac.gust.enabled = false;
  ac.turbulence_altitude_m = kH;
  ac.tanker_speed_mps = kV;
  AtmosphereModel atmo(ac);
  HoseModel m(law_params(), table1(), Vector3d::Zero(), 1e-6, 1e-8);
  m.set_state(m.equilibrium(HoseInputs{}), 0.0);
  const Vector3d eq = m.positions(m.state()).back();
  const double dt = 0.01;
  const int settle = 3000, n = static_cast<int>(seconds / dt);
  double sy = 0, sz = 0, my = 0, mz = 0;
  std::vector<Vector3d> d;
  d.reserve(n);
  for (int k = 0; k < settle + n; ++k) {
    const double t1 = (k + 1) * dt;
    TankerPose tk;
    tk.p_ned = Vector3d(kV * t1, 0, -kH);
    const auto p = m.positions(m.state());
    HoseInputs in;
    for (size_t i = 1; i < p.size(); ++i) in.wind_T.push_back(atmo.at(t1, tk.p_ned + p[i], tk, false).wind_ned);
    in.drogue_wind_T = in.wind_T.back();
    if (paths == Paths::DrogueOnly) in.wind_T.clear();
    m.advance(t1, in);
    if (k >= settle) {
      const Vector3d e = m.positions(m.state()).back() - eq;
      d.push_back(e);
      my += e.y();
      mz += e.z();
    }
  }
  my /= n;
  mz /= n;
  Flown f;
  for (const auto& e : d) {
    sy += (e.y() - my) * (e.y() - my);
    sz += (e.z() - mz) * (e.z() - mz);
    const double r = std::hypot(e.y() - my, e.z() - mz);
    f.max_r = std::max(f.max_r, r);
    if (r < 0.2) f.within_rc += 1.0 / n;
  }
  f.rms_y = std::sqrt(sy / n);
  f.rms_z = std::sqrt(sz / n);
  return f;
}
}  // namespace

TEST(HoseTurbulence, DrogueRmsInLightAndModerateTurbulenceMatchesTheLinearEstimate) {
 for (const auto law : {aar::tanker::DrogueWindForce::RelativeWind, aar::tanker::DrogueWindForce::Identified}) {
  g_law = law;
  const char* law_name = law == aar::tanker::DrogueWindForce::Identified ? "identified" : "relative_wind";
  std::printf("drogue wind law %s\n", law_name);
  const double gy = static_gain(1), gz = static_gain(2);
  const double dgy = static_gain(1, Paths::DrogueOnly), dgz = static_gain(2, Paths::DrogueOnly);
  // z per m/s of steady axial wind (the drogue's drag grows, the hose hangs straighter)
  const double gzu = static_gain(2, Paths::All, 0), dgzu = static_gain(2, Paths::DrogueOnly, 0);
  const Mode my = release(1), mz = release(2);
  std::printf("static gain per m/s of steady wind: y %.4f m, z %.4f m, z from axial wind %.4f m (drogue alone: "
              "y %.4f m, z %.4f m, z from axial %.4f m; 15 m / 120 m/s = %.4f); lateral mode %.2f s, zeta %.3f; "
              "vertical mode %.2f s, zeta %.3f\n",
              gy, gz, gzu, dgy, dgz, dgzu, 15.0 / kV, 2 * M_PI / my.wn, my.zeta, 2 * M_PI / mz.wn, mz.zeta);
  ASSERT_GT(my.wn, 0.0);
  ASSERT_GT(mz.wn, 0.0);
  struct Case {
    const char* name;
    TurbulenceLevel level;
  };
  for (const Case c : {Case{"light", TurbulenceLevel::P1e2}, Case{"moderate", TurbulenceLevel::P1e3}}) {
    const double sigma = aar::atmosphere::poe_sigma(c.level, kH);
    struct Run {
      const char* what;
      Paths paths;
      double gy, gz, gzu;
      double ry = 0, rz = 0, mr = 0, in = 0, ey = 0, ez = 0;
    };
    Run runs[2] = {{"field on the drogue and every link", Paths::All, gy, gz, gzu},
                   {"field on the drogue alone", Paths::DrogueOnly, dgy, dgz, dgzu}};
    const int seeds = 2;
    const double seconds = 300.0;
    for (Run& r : runs) {
      r.ey = linear_rms(sigma, r.gy, my);
      r.ez = linear_rms(sigma, r.gz, mz, r.gzu);
      for (int s = 1; s <= seeds; ++s) {
        const Flown f = fly(c.level, s, seconds, r.paths);
        std::printf("  %s, %s, seed %d: rms y %.3f m, z %.3f m, max radial %.3f m, within 0.2 m of the mean "
                    "%.0f %% of the time\n",
                    c.name, r.what, s, f.rms_y, f.rms_z, f.max_r, 100 * f.within_rc);
        r.ry += f.rms_y * f.rms_y / seeds;
        r.rz += f.rms_z * f.rms_z / seeds;
        r.mr = std::max(r.mr, f.max_r);
        r.in += f.within_rc / seeds;
      }
      r.ry = std::sqrt(r.ry);
      r.rz = std::sqrt(r.rz);
      // A fixed aim at the mean (Strategy 1 once learned, a perfect receiver) meets the
      // drogue within R_C with the probability that a 2-D Gaussian of these RMS values falls
      // inside 0.2 m: 1 - exp(-R_C^2 / (2 s_y s_z)) for s_y ~ s_z.
      const double bound = 1.0 - std::exp(-0.04 / (2.0 * r.ey * r.ez));
      std::printf("%s (sigma %.2f m/s, L %.1f m), %s: flown rms y %.3f m, z %.3f m over %d seeds x %.0f s "
                  "(max radial %.3f m, within R_C of the mean %.0f %% of the time); linear estimate y %.3f m, "
                  "z %.3f m (Gaussian within R_C: %.0f %%)\n",
                  c.name, sigma, kL, r.what, r.ry, r.rz, seeds, seconds, r.mr, 100 * r.in, r.ey, r.ez,
                  100 * bound);
    }
    // Measured 18 Dec, flown / estimate, light and moderate: relative wind (the default),
    // whole field 1.04 (y), 0.96-0.97 (z), the drogue alone 1.03-1.04 (y), 0.95-0.96 (z);
    // identified law, whole field 1.04-1.05 (y), 0.95 (z), the drogue alone 1.03 (y),
    // 0.93-0.94 (z). The vertical estimate needs the along-track gust: the drogue's z
    // responds to an axial force (its drag pulls the hose straighter, 0.071 m per m/s of
    // steady axial wind); with the vertical gust alone z came out 1.15x (relative wind) and
    // 1.3-1.4x (identified) the estimate. A 300 s record at these long correlation times
    // (L / V = 4.4 s, quasi-static content down to ~0.05 Hz) scatters by ~5-10 % per seed.
    EXPECT_NEAR(runs[1].ry / runs[1].ey, 1.0, 0.25) << c.name << " " << law_name;
    EXPECT_NEAR(runs[1].rz / runs[1].ez, 1.0, 0.25) << c.name << " " << law_name;
    EXPECT_NEAR(runs[0].ry / runs[0].ey, 1.0, 0.25) << c.name << " " << law_name;
    EXPECT_NEAR(runs[0].rz / runs[0].ez, 1.0, 0.25) << c.name << " " << law_name;
    // The links' gusts add to the drogue's own motion (same field, same sign statically).
    EXPECT_GT(runs[0].rz, 0.9 * runs[1].rz) << c.name << " " << law_name;
  }
 }
}

// The identified law: a steady wind on the drogue acts as the force
// [rho S C V u_w, q S C_beta v_w / V, q S C_beta w_w / V] and nothing else, so the drogue
// settles where that force, applied in still air, puts it.
TEST(HoseTurbulence, IdentifiedWindOnTheDrogueIsTheLinearForce) {
  HoseParams p;
  p.drogue_wind_force = aar::tanker::DrogueWindForce::Identified;
  const FlightCondition c = table1();
  const double S = M_PI * p.drogue_radius_m * p.drogue_radius_m, q = 0.5 * c.density_kgpm3 * kV * kV;
  const double C = p.drogue_cd * p.drogue_drag_factor;
  const Vector3d w(0.8, 1.2, -1.0);
  HoseInputs windy, pushed;
  windy.drogue_wind_T = w;
  pushed.drogue_force_T = Vector3d(c.density_kgpm3 * S * C * kV * w.x(), q * S * p.drogue_side_force_slope * w.y() / kV,
                                   q * S * p.drogue_side_force_slope * w.z() / kV);
  HoseModel m(p, c, Vector3d::Zero());
  const Vector3d a = m.positions(m.equilibrium(windy)).back(), b = m.positions(m.equilibrium(pushed)).back();
  const Vector3d still = m.positions(m.equilibrium(HoseInputs{})).back();
  std::printf("steady wind [0.8, 1.2, -1.0] m/s on the drogue: offset [%.4f, %.4f, %.4f] m; the linear force "
              "[%.1f, %.1f, %.1f] N in still air: [%.4f, %.4f, %.4f] m\n",
              (a - still).x(), (a - still).y(), (a - still).z(), pushed.drogue_force_T.x(), pushed.drogue_force_T.y(),
              pushed.drogue_force_T.z(), (b - still).x(), (b - still).y(), (b - still).z());
  EXPECT_GT((a - still).norm(), 0.05);
  EXPECT_LT((a - b).norm(), 1e-6);
  // The relative-wind law rotates the whole drag: its cross-flow derivative is C, not C_beta.
  HoseParams r = p;
  r.drogue_wind_force = aar::tanker::DrogueWindForce::RelativeWind;
  EXPECT_EQ(HoseParams{}.drogue_wind_force, aar::tanker::DrogueWindForce::RelativeWind);  // the default
  HoseModel mr(r, c, Vector3d::Zero());
  HoseInputs side;
  side.drogue_wind_T = Vector3d(0, 0.5, 0);
  const double dy_id = (m.positions(m.equilibrium(side)).back() - still).y();
  const double dy_rw = (mr.positions(mr.equilibrium(side)).back() - still).y();
  std::printf("0.5 m/s steady side wind on the drogue: identified %.4f m, relative wind %.4f m (C_beta / C = %.3f)\n",
              dy_id, dy_rw, p.drogue_side_force_slope / C);
  EXPECT_NEAR(dy_id / dy_rw, p.drogue_side_force_slope / C, 0.03);
}

// In still air the two laws are the same model: the same release, bit for bit.
TEST(HoseTurbulence, TheWindLawsAgreeInStillAirBitForBit) {
  HoseParams a, b;
  a.drogue_wind_force = aar::tanker::DrogueWindForce::Identified;
  b.drogue_wind_force = aar::tanker::DrogueWindForce::RelativeWind;
  HoseModel ma(a, table1(), Vector3d::Zero(), 1e-6, 1e-8), mb(b, table1(), Vector3d::Zero(), 1e-6, 1e-8);
  HoseInputs push;
  push.drogue_force_T = Vector3d(20, 60, -40);
  ma.set_state(ma.equilibrium(push), 0.0);
  mb.set_state(mb.equilibrium(push), 0.0);
  for (int k = 0; k < 500; ++k) {
    ma.advance((k + 1) * 0.01, HoseInputs{});
    mb.advance((k + 1) * 0.01, HoseInputs{});
  }
  const Eigen::VectorXd xa = ma.state(), xb = mb.state();
  ASSERT_EQ(xa.size(), xb.size());
  for (Eigen::Index i = 0; i < xa.size(); ++i) EXPECT_EQ(xa[i], xb[i]) << i;
}
