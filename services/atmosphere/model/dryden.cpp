#include "dryden.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace aar::atmosphere {

namespace {

constexpr double kFt = 0.3048;       // [m/ft]
constexpr double kKnot = 0.514444;   // [m/s per kt]
constexpr double kPi = 3.14159265358979323846;

// MIL-F-8785C Fig. 7 (p. 49), probability-of-exceedance curves, sigma [ft/s] against
// altitude [ft]; the values as tabulated in JSBSim's FGWinds (POE_Table). Rows: 2e-1,
// 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6.
constexpr double kPoeAlt[12] = {500,   1750,  3750,  7500,  15000, 25000,
                                35000, 45000, 55000, 65000, 75000, 80000};
constexpr double kPoeSigma[7][12] = {
    {3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0},
    {8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0},
    {11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1},
    {15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1},
    {18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2}};

int poe_row(TurbulenceLevel l) {
  switch (l) {
    case TurbulenceLevel::P2e1: return 0;
    case TurbulenceLevel::P1e1: return 1;
    case TurbulenceLevel::P1e2: return 2;
    case TurbulenceLevel::P1e3: return 3;
    case TurbulenceLevel::P1e4: return 4;
    case TurbulenceLevel::P1e5: return 5;
    case TurbulenceLevel::P1e6: return 6;
    default: return -1;
  }
}

// Eigen square root factor S (S S^T = M) of a symmetric positive semi-definite matrix;
// tiny negative eigenvalues from rounding are clamped to zero.
Eigen::MatrixXd psd_factor(const Eigen::MatrixXd& M) {
  const Eigen::MatrixXd Ms = 0.5 * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Ms);
  Eigen::VectorXd l = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * l.asDiagonal();
}

// Forming filter (1 + sqrt3 tau D) / (1 + tau D)^2 followed by the rate filter
// sign * D / (1 + tau_r D): states x1, x2 (controllable canonical form), x3 (rate).
LinearSde lateral_sde(double tau, double tau_r, double sign) {
  const double s3 = std::sqrt(3.0);
  LinearSde s;
  s.A = Eigen::MatrixXd::Zero(3, 3);
  s.A(0, 1) = 1.0;
  s.A(1, 0) = -1.0 / (tau * tau);
  s.A(1, 1) = -2.0 / tau;
  // v = x1 / tau^2 + sqrt3 / tau x2;  v' = x2 / tau^2 + sqrt3 / tau x2' ;  tau_r x3' = v' - x3
  s.A(2, 0) = (s3 / tau) * s.A(1, 0) / tau_r;
  s.A(2, 1) = (1.0 / (tau * tau) + (s3 / tau) * s.A(1, 1)) / tau_r;
  s.A(2, 2) = -1.0 / tau_r;
  s.B = Eigen::MatrixXd::Zero(3, 1);
  s.B(1, 0) = 1.0;
  s.B(2, 0) = (s3 / tau) / tau_r;
  s.C = Eigen::MatrixXd::Zero(2, 3);
  s.C(0, 0) = 1.0 / (tau * tau);
  s.C(0, 1) = s3 / tau;
  s.C(1, 2) = sign;
  return s;
}

LinearSde first_order_sde(double tau) {
  LinearSde s;
  s.A = Eigen::MatrixXd::Constant(1, 1, -1.0 / tau);
  s.B = Eigen::MatrixXd::Constant(1, 1, 1.0);
  s.C = Eigen::MatrixXd::Constant(1, 1, 1.0);
  return s;
}

}  // namespace

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

TurbulenceLevel parse_level(const std::string& n) {
  if (n == "none") return TurbulenceLevel::None;
  if (n == "2e-1") return TurbulenceLevel::P2e1;
  if (n == "small" || n == "1e-1") return TurbulenceLevel::P1e1;
  if (n == "light" || n == "1e-2") return TurbulenceLevel::P1e2;
  if (n == "moderate" || n == "1e-3") return TurbulenceLevel::P1e3;
  if (n == "1e-4") return TurbulenceLevel::P1e4;
  if (n == "severe" || n == "1e-5") return TurbulenceLevel::P1e5;
  if (n == "1e-6") return TurbulenceLevel::P1e6;
  if (n == "sigma") return TurbulenceLevel::Sigma;
  throw std::invalid_argument("turbulence level '" + n +
                              "' is unknown: use none, small (1e-1), light (1e-2), moderate "
                              "(1e-3), severe (1e-5), 2e-1, 1e-4, 1e-6 or sigma");
}

double poe_sigma(TurbulenceLevel level, double altitude_m) {
  const int row = poe_row(level);
  if (row < 0) throw std::invalid_argument("poe_sigma: level is not a probability level");
  const double h = std::clamp(altitude_m / kFt, kPoeAlt[0], kPoeAlt[11]);
  int i = 0;
  while (i < 10 && h > kPoeAlt[i + 1]) ++i;
  const double f = (h - kPoeAlt[i]) / (kPoeAlt[i + 1] - kPoeAlt[i]);
  return kFt * (kPoeSigma[row][i] + f * (kPoeSigma[row][i + 1] - kPoeSigma[row][i]));
}

DrydenParams dryden_params(TurbulenceLevel level, double sigma_mps, double altitude_m,
                           double span_m) {
  if (!(span_m > 0)) throw std::invalid_argument("dryden_params: span must be > 0");
  DrydenParams out;
  out.span_m = span_m;
  if (level == TurbulenceLevel::None) {
    out.sigma_u = out.sigma_v = out.sigma_w = 0.0;
    return out;
  }
  const double hft = altitude_m / kFt;
  // Medium/high altitude values at altitude h_ft (>= 2000 ft).
  auto high = [&](double h_ft) {
    DrydenParams p;
    p.span_m = span_m;
    p.L_u = p.L_v = p.L_w = 1750.0 * kFt;
    const double s = level == TurbulenceLevel::Sigma ? sigma_mps : poe_sigma(level, h_ft * kFt);
    p.sigma_u = p.sigma_v = p.sigma_w = s;
    return p;
  };
  // Low-altitude values at h_ft (<= 1000 ft).
  auto low = [&](double h_ft) {
    double sw;
    switch (level) {
      case TurbulenceLevel::Sigma: sw = sigma_mps; break;
      case TurbulenceLevel::P1e1: sw = 0.1 * 7.5 * kKnot; break;  // aarsim assumption
      case TurbulenceLevel::P1e2: sw = 0.1 * 15.0 * kKnot; break;
      case TurbulenceLevel::P1e3: sw = 0.1 * 30.0 * kKnot; break;
      case TurbulenceLevel::P1e5: sw = 0.1 * 45.0 * kKnot; break;
      default:
        throw std::invalid_argument(
            "turbulence: MIL-F-8785C gives low-altitude (< 2000 ft) intensities only for "
            "light, moderate and severe; use one of those, small, or sigma");
    }
    const double hc = std::max(h_ft, 10.0);
    const double k = 0.177 + 0.000823 * hc;
    DrydenParams p;
    p.span_m = span_m;
    p.L_w = hc * kFt;
    p.L_u = p.L_v = hc / std::pow(k, 1.2) * kFt;
    p.sigma_w = sw;
    p.sigma_u = p.sigma_v = sw / std::pow(k, 0.4);
    return p;
  };
  if (hft >= 2000.0) return high(hft);
  if (hft <= 1000.0) return low(hft);
  const DrydenParams a = low(1000.0), b = high(2000.0);
  const double f = (hft - 1000.0) / 1000.0;
  auto mix = [f](double x, double y) { return x + f * (y - x); };
  out.sigma_u = mix(a.sigma_u, b.sigma_u);
  out.sigma_v = mix(a.sigma_v, b.sigma_v);
  out.sigma_w = mix(a.sigma_w, b.sigma_w);
  out.L_u = mix(a.L_u, b.L_u);
  out.L_v = mix(a.L_v, b.L_v);
  out.L_w = mix(a.L_w, b.L_w);
  return out;
}

double sigma_p(const DrydenParams& p) {
  const double b = p.span_m;
  const double var = (p.sigma_w * p.sigma_w / p.L_w) * 0.8 *
                     std::cbrt(kPi * p.L_w / (4.0 * b)) * kPi * kPi / (8.0 * b);
  return std::sqrt(var);
}

Eigen::MatrixXd stationary_covariance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const int n = static_cast<int>(A.rows());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd K(n * n, n * n);
  // vec(A P + P A^T) = (I (x) A + A (x) I) vec(P), column-major vec.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      K.block(i * n, j * n, n, n) = I(i, j) * A + A(i, j) * I;
  const Eigen::MatrixXd Q = B * B.transpose();
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n);
  Eigen::VectorXd x = K.fullPivLu().solve(-q);
  Eigen::MatrixXd P = Eigen::Map<Eigen::MatrixXd>(x.data(), n, n);
  return 0.5 * (P + P.transpose());
}

void LinearSde::discretize(double h, double sigma0) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd P1 = stationary_covariance(A, B);
  const double var0 = (C.row(0) * P1 * C.row(0).transpose())(0, 0);
  assert(var0 > 0);
  const double g = sigma0 / std::sqrt(var0);
  B *= g;
  P = g * g * P1;
  // Van Loan (1978): expm([[-A, B B^T], [0, A^T]] h) = [[., E12], [0, Phi^T]], Q_d = Phi E12.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -A * h;
  M.topRightCorner(n, n) = B * B.transpose() * h;
  M.bottomRightCorner(n, n) = A.transpose() * h;
  const Eigen::MatrixXd E = M.exp();
  Phi = E.bottomRightCorner(n, n).transpose();
  const Eigen::MatrixXd Qd = Phi * E.topRightCorner(n, n);
  S = psd_factor(Qd);
}

FrozenField::FrozenField(const FrozenFieldConfig& cfg) : cfg_(cfg) {
  if (!(cfg.grid_m > 0) || !(cfg.lane_spacing_m > 0) || !(cfg.history_m > 10 * cfg.grid_m))
    throw std::invalid_argument("FrozenField: grid_m, lane_spacing_m and history_m must be > 0");
  const DrydenParams& p = cfg.params;
  const double b = p.span_m;
  u_ = first_order_sde(p.L_u);
  v_ = lateral_sde(p.L_v, 3.0 * b / kPi, +1.0);   // r = +D / (1 + 3b/pi D) v
  w_ = lateral_sde(p.L_w, 4.0 * b / kPi, -1.0);   // q = -D / (1 + 4b/pi D) w
  p_ = first_order_sde(4.0 * b / kPi);
  sigma_p_ = aar::atmosphere::sigma_p(p);
  u_.discretize(cfg.grid_m, p.sigma_u);
  v_.discretize(cfg.grid_m, p.sigma_v);
  w_.discretize(cfg.grid_m, p.sigma_w);
  p_.discretize(cfg.grid_m, sigma_p_);
}

double FrozenField::normal(std::mt19937_64& rng) {
  // Box-Muller with 53-bit uniforms; u1 in (0, 1].
  const double u1 = 1.0 - static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

FrozenField::Lane& FrozenField::lane(int64_t j) {
  auto it = lanes_.find(j);
  if (it != lanes_.end()) return it->second;
  Lane ln;
  ln.rng.seed(splitmix64(cfg_.seed ^ splitmix64(static_cast<uint64_t>(j) + 0x5EEDULL)));
  auto draw = [&](const LinearSde& s) {
    Eigen::VectorXd z(s.A.rows());
    for (int i = 0; i < z.size(); ++i) z(i) = normal(ln.rng);
    return Eigen::VectorXd(psd_factor(s.P) * z);
  };
  ln.xu = draw(u_);
  ln.xv = draw(v_);
  ln.xw = draw(w_);
  ln.xp = draw(p_);
  return lanes_.emplace(j, std::move(ln)).first->second;
}

void FrozenField::generate_to(Lane& ln, int64_t n) {
  const size_t keep = static_cast<size_t>(std::ceil(cfg_.history_m / cfg_.grid_m)) + 2;
  auto advance = [&](const LinearSde& s, Eigen::VectorXd& x) {
    Eigen::VectorXd z(x.size());
    for (int i = 0; i < z.size(); ++i) z(i) = normal(ln.rng);
    x = s.Phi * x + s.S * z;
  };
  while (ln.next <= n) {
    const double u = (u_.C.row(0) * ln.xu)(0);
    const double v = (v_.C.row(0) * ln.xv)(0), r = (v_.C.row(1) * ln.xv)(0);
    const double w = (w_.C.row(0) * ln.xw)(0), q = (w_.C.row(1) * ln.xw)(0);
    const double p = (p_.C.row(0) * ln.xp)(0);
    ln.samples.push_back({u, v, w, p, q, r});
    ++ln.next;
    advance(u_, ln.xu);
    advance(v_, ln.xv);
    advance(w_, ln.xw);
    advance(p_, ln.xp);
    while (ln.samples.size() > keep) {
      ln.samples.pop_front();
      ++ln.first;
    }
  }
}

std::array<double, 6> FrozenField::lane_value(Lane& ln, double xi) {
  const double s = (xi - cfg_.xi_start_m) / cfg_.grid_m;
  if (!(s >= 0.0))
    throw std::out_of_range("turbulence field: along-track coordinate " + std::to_string(xi) +
                            " m is before the start of the field (" +
                            std::to_string(cfg_.xi_start_m) + " m)");
  const double fl = std::floor(s);
  const int64_t n = static_cast<int64_t>(fl);
  const double f = s - fl;
  generate_to(ln, n + 1);
  if (n < ln.first)
    throw std::out_of_range("turbulence field: along-track coordinate " + std::to_string(xi) +
                            " m is more than history_m behind the most forward point");
  const auto& a = ln.samples[static_cast<size_t>(n - ln.first)];
  const auto& b = ln.samples[static_cast<size_t>(n + 1 - ln.first)];
  std::array<double, 6> out;
  for (int i = 0; i < 6; ++i) out[i] = a[i] + f * (b[i] - a[i]);
  return out;
}

TurbulenceSample FrozenField::at(double xi, double eta) {
  const double sl = eta / cfg_.lane_spacing_m;
  const double jf = std::floor(sl);
  const int64_t j = static_cast<int64_t>(jf);
  const double a = sl - jf;
  std::array<double, 6> v = lane_value(lane(j), xi);
  if (a > 0.0) {
    const double c = std::cos(0.5 * kPi * a), s = std::sin(0.5 * kPi * a);
    const std::array<double, 6> v2 = lane_value(lane(j + 1), xi);
    for (int i = 0; i < 6; ++i) v[i] = c * v[i] + s * v2[i];
  }
  TurbulenceSample out;
  out.uvw = {v[0], v[1], v[2]};
  out.pqr = {v[3], v[4], v[5]};
  return out;
}

}  // namespace aar::atmosphere
