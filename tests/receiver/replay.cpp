// aar-receiver-replay: re-fly a recorded receiver run (receiver-<id>.csv, written with
// receivers[].record_csv: true) without DDS, open loop in the guidance (the recorded
// reference is replayed, not recomputed), to study the autopilot offline.
//   aar-receiver-replay FILE.csv [--class high|medium|low] [--no-turb-pqr] [--no-wind]
//       [--no-refv] [--wind-scale S] [--t-end T] [--out OUT.csv]
// Prints the max |probe - reference| (drogue frame) after t = 5 s and where it happened,
// max bank/alpha, and the time the integration failed (if it did).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "autopilot_env.h"
#include "f16_receiver.h"

using namespace aar::receiver;
using namespace aar::receiver::test;

// --sine CLASS AY AZ PERIOD T_END: synthetic drogue oscillation (y sin, z sin(+1 rad)),
// reference and its exact velocity, still air; prints the amplitude ratio and error.
// Study overrides from the environment: AAR_QLON (10 values), AAR_RLON (2), AAR_QLAT (9),
// AAR_RLAT (2), AAR_WREF (command filter bandwidth), AAR_ZREF (its damping), AAR_AMAX
// (max_command_accel), AAR_AFFBW (accel_ff_bandwidth), AAR_CI (conditional_integration 0/1).
static void env_overrides(AutopilotConfig& a) {
  env_weights(a);
  double g = 0;
  if (env_values("AAR_EULER", &g, 1)) a.euler_rate_feedback = g != 0;
  double am = 0, ab = 0;
  if (env_values("AAR_AMAX", &am, 1)) a.max_command_accel = am;
  if (env_values("AAR_AFFBW", &ab, 1)) a.accel_ff_bandwidth = ab;
  double ci = 1;
  if (env_values("AAR_CI", &ci, 1)) a.conditional_integration = ci != 0;
  double ra = 0;
  if (env_values("AAR_REFACC", &ra, 1)) {
    a.reference_accel_feedforward = ra > 0;
    if (ra > 0) a.ref_accel_bandwidth = ra;
  }
  double eb = 1;
  if (env_values("AAR_EBAND", &eb, 1)) a.engine_band_limit = eb != 0;
  double wr = 0, zr = 0;
  if (env_values("AAR_WREF", &wr, 1)) {
    a.custom_reference_model = true;
    a.reference_bandwidth = wr;
    a.reference_damping = env_values("AAR_ZREF", &zr, 1) ? zr : 1.0;
  }
}

static int sine(int argc, char** argv) {
  if (argc < 7) return 2;
  F16ReceiverConfig c;
  c.air = {0.909, 328.58};
  c.autopilot.cls = parse_maneuverability(argv[2]);
  env_overrides(c.autopilot);
  const double ay = std::atof(argv[3]), az = std::atof(argv[4]), per = std::atof(argv[5]), te = std::atof(argv[6]);
  c.start_probe_ned = {0, 0, -3000};
  F16Receiver r(c);
  const double w = 2 * M_PI / per, dt = 0.01;
  const bool trace = std::getenv("AAR_TRACE") != nullptr;  // a line per 0.1 s
  const double ramp = std::getenv("AAR_RAMP") ? std::atof(std::getenv("AAR_RAMP")) : 0.0;
  double amp_y = 0, amp_z = 0, ey = 0, ez = 0, max_phi = 0;
  for (int k = 0; k * dt < te; ++k) {
    const double t = k * dt;
    ReceiverInputs in;
    in.density = c.air.density;
    in.speed_of_sound = c.air.speed_of_sound;
    // AAR_RAMP=T: the amplitude grows as a smoothstep over the first T s (no velocity step at t = 0)
    double e = 1, de = 0;
    if (ramp > 0 && t < ramp) {
      const double u = t / ramp;
      e = u * u * (3 - 2 * u);
      de = 6 * u * (1 - u) / ramp;
    }
    in.target_ned = c.start_probe_ned + Eigen::Vector3d(120 * t, e * ay * std::sin(w * t), e * az * std::sin(w * t + 1));
    in.target_vel_ned = {120, ay * (e * w * std::cos(w * t) + de * std::sin(w * t)),
                         az * (e * w * std::cos(w * t + 1) + de * std::sin(w * t + 1))};
    try {
      r.step(in, dt);
    } catch (const std::exception& e) {
      std::printf("failed at %.2f s\n", t);
      return 1;
    }
    const double tt = t + dt;
    const auto o = r.outputs();
    if (trace && k % 10 == 0) {
      const Eigen::Vector3d d = o.probe_ned - c.start_probe_ned - Eigen::Vector3d(120 * tt, 0, 0);
      std::printf("%.2f y %.3f ref %.3f z %.3f phi %.1f theta %.2f psi %.2f beta %.2f p %.1f r %.1f el %.1f ail %.1f rud %.1f thr %.2f V %.2f\n", tt, d.y(),
                  ay * std::sin(w * tt), d.z(), o.euler.x() * kDeg, o.euler.y() * kDeg, o.euler.z() * kDeg, o.beta * kDeg,
                  o.pqr.x() * kDeg, o.pqr.z() * kDeg, o.surfaces.x() * kDeg, o.surfaces.y() * kDeg, o.surfaces.z() * kDeg, o.throttle, o.airspeed);
    }
    if (tt > te / 2) {
      const Eigen::Vector3d d = o.probe_ned - c.start_probe_ned;
      amp_y = std::max(amp_y, std::abs(d.y()));
      amp_z = std::max(amp_z, std::abs(d.z()));
      ey = std::max(ey, std::abs(d.y() - ay * std::sin(w * tt)));
      ez = std::max(ez, std::abs(d.z() - az * std::sin(w * tt + 1)));
      max_phi = std::max(max_phi, std::abs(o.euler.x()));
    }
  }
  std::printf("class %s sine y %.2f z %.2f m period %.1f s: probe amp y %.3f z %.3f, max err y %.3f (%.0f %%) z %.3f (%.0f %%), max phi %.1f deg\n",
              argv[2], ay, az, per, amp_y, amp_z, ey, ay > 0 ? 100 * ey / ay : 0.0, ez, az > 0 ? 100 * ez / az : 0.0, max_phi * kDeg);
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--sine") return sine(argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE.csv [--class C] [--no-turb-pqr] [--no-wind] [--no-refv] "
                 "[--wind-scale S] [--t-end T] [--out OUT.csv]\n", argv[0]);
    return 2;
  }
  std::string cls = "high", out_path;
  bool turb = true, wind = true, refv = true;
  double wscale = 1.0, t_end = 1e9;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--class" && i + 1 < argc) cls = argv[++i];
    else if (a == "--no-turb-pqr") turb = false;
    else if (a == "--no-wind") wind = false;
    else if (a == "--no-refv") refv = false;
    else if (a == "--wind-scale" && i + 1 < argc) wscale = std::atof(argv[++i]);
    else if (a == "--t-end" && i + 1 < argc) t_end = std::atof(argv[++i]);
    else if (a == "--out" && i + 1 < argc) out_path = argv[++i];
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  std::ifstream f(argv[1]);
  if (!f) {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 2;
  }
  std::string line;
  std::getline(f, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(std::atof(c.c_str()));
    if (v.size() >= 18) rows.push_back(v);
  }
  if (rows.size() < 2) {
    std::fprintf(stderr, "%s: no data\n", argv[1]);
    return 2;
  }
  const double dt = rows[1][0] - rows[0][0];
  F16ReceiverConfig c;
  c.air = {rows[0][16], rows[0][17]};
  c.autopilot.cls = parse_maneuverability(cls);
  env_overrides(c.autopilot);
  // Start: the first recorded probe minus one step of motion is close enough; use the
  // reference origin + the first recorded probe position.
  const Eigen::Vector3d origin0(rows[0][7], rows[0][8], rows[0][9]);
  c.start_probe_ned = origin0 + Eigen::Vector3d(rows[0][18], rows[0][19], rows[0][20]);
  c.speed_mps = 120.0;
  c.altitude_m = -c.start_probe_ned.z();
  F16Receiver r(c);
  std::ofstream out;
  if (!out_path.empty()) {
    out.open(out_path);
    out << "t,ref_y,ref_z,probe_y,probe_z,phi,theta,alpha,el,ail,rdr\n";
  }
  double max_err = 0, t_max = 0, max_phi = 0, max_alpha = 0;
  double fail_t = -1;
  const double V = c.speed_mps;
  for (const auto& v : rows) {
    const double t = v[0];
    if (t > t_end) break;
    ReceiverInputs in;
    const Eigen::Vector3d ref(v[1], v[2], v[3]), rv(v[4], v[5], v[6]), origin(v[7], v[8], v[9]);
    in.target_ned = origin + ref;
    in.target_vel_ned = Eigen::Vector3d(V, 0, 0) + (refv ? rv : Eigen::Vector3d::Zero());
    in.wind_ned = wind ? Eigen::Vector3d(Eigen::Vector3d(v[10], v[11], v[12]) * wscale) : Eigen::Vector3d::Zero();
    in.turb_pqr = turb ? Eigen::Vector3d(Eigen::Vector3d(v[13], v[14], v[15]) * wscale) : Eigen::Vector3d::Zero();
    in.density = v[16];
    in.speed_of_sound = v[17];
    try {
      r.step(in, dt);
    } catch (const std::exception& e) {
      fail_t = t;
      std::printf("failed at t = %.2f s: %s\n", t, e.what());
      break;
    }
    const auto o = r.outputs();
    const Eigen::Vector3d pd = o.probe_ned - (origin + Eigen::Vector3d(V, 0, 0) * dt);
    const double err = std::hypot(pd.y() - ref.y(), pd.z() - ref.z());
    if (t > 5.0 && err > max_err) {
      max_err = err;
      t_max = t;
    }
    max_phi = std::max(max_phi, std::abs(o.euler.x()));
    max_alpha = std::max(max_alpha, std::abs(o.alpha));
    if (out.is_open())
      out << t << ',' << ref.y() << ',' << ref.z() << ',' << pd.y() << ',' << pd.z() << ',' << o.euler.x() << ','
          << o.euler.y() << ',' << o.alpha << ',' << o.surfaces.x() << ',' << o.surfaces.y() << ','
          << o.surfaces.z() << '\n';
  }
  std::printf("%s class %s turb_pqr %d wind %d (x%.2f) refv %d: max lateral error %.3f m at t = %.2f s, "
              "max |phi| %.1f deg, max |alpha| %.1f deg, rhs/step %.1f%s\n",
              argv[1], cls.c_str(), turb, wind, wscale, refv, max_err, t_max, max_phi * kDeg, max_alpha * kDeg,
              r.rhs_evaluations() / (r.time() / dt), fail_t >= 0 ? " DIVERGED" : "");
  return fail_t >= 0 ? 1 : 0;
}
