// Multi-link hose-drogue model: equations in hose_model.h.
#include "hose_model.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "aar/physics/bow_wave.h"
#include "fast_nvector.h"

namespace aar::tanker {

using Eigen::Vector3d;

double skin_friction_coefficient(double re) {
  if (re <= 1e4) return 4.6409 * std::pow(re, -0.667);
  // exp(p log re) instead of pow(re, p): within 1 ulp, 30 % cheaper (the hose's axial
  // Reynolds number, about 2e5, takes this branch in every link at every evaluation).
  if (re <= 1e10) return 0.0464 * std::exp(-0.1667 * std::log(re));
  return 0.001;
}

double normal_drag_coefficient(double re) {
  if (re <= 1.0) return 10.0 * std::pow(re, -0.801);
  if (re <= 180.0) return 10.0 * std::pow(re, -0.408);
  if (re <= 4e5) return 1.2;
  if (re <= 4e6) return 0.002128 * std::pow(re, 0.352);
  return 0.45;
}

void HoseParams::validate() const {
  auto bad = [](const std::string& what) {
    throw std::invalid_argument("hose parameters: " + what);
  };
  if (links < 1 || links > 127) bad("links must be in [1, 127] (DrogueState holds 128 nodes)");
  if (!(hose_length_m > 0)) bad("hose_length_m must be > 0");
  if (!(line_density_kgpm > 0)) bad("hose_line_density_kgpm must be > 0");
  if (!(hose_diameter_m > 0)) bad("hose_diameter_m must be > 0");
  if (!(drogue_mass_kg > 0)) bad("drogue_mass_kg must be > 0");
  if (!(drogue_radius_m > 0)) bad("drogue_radius_m must be > 0");
  if (!(drogue_side_force_slope >= 0)) bad("drogue_side_force_slope must be >= 0");
  if (!(drogue_cd >= 0) || !(drogue_drag_factor >= 0) || !(hose_normal_drag_factor >= 0)) {
    bad("drag coefficients and factors must be >= 0");
  }
}

struct HoseModel::Work {
  const HoseModel* model = nullptr;
  const HoseInputs* in = nullptr;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  N_Vector atol_v = nullptr;  // per-component absolute tolerances (set_rate_tolerance)
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  void* mem = nullptr;
  bool initialized = false;
  std::string rhs_error;
  double t = 0.0;  // time of the current right-hand-side evaluation (the capture's moving tip)
  // scratch for derivative() (single-threaded use)
  std::vector<Vector3d> n, e1, e2, nd, ndd0, p, v, q, acc;
  std::vector<double> lo, di, up, rhs, ten, inv_c2sq;
  ~Work() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (NLS) SUNNonlinSolFree(NLS);
    if (A) SUNMatDestroy(A);
    if (atol_v) N_VDestroy(atol_v);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

namespace {

int hose_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* w = static_cast<HoseModel::Work*>(user);
  w->t = t;
  w->model->derivative(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), *w->in);
  const double* d = N_VGetArrayPointer(ydot);
  for (int i = 0, n = w->model->state_size(); i < n; ++i) {
    if (!std::isfinite(d[i])) return 1;  // recoverable: CVODE retries with a smaller step
  }
  return 0;
}

void check_flag(int flag, const char* call) {
  if (flag < 0) {
    throw std::runtime_error(std::string("hose model: CVODE ") + call + " failed (flag " +
                             std::to_string(flag) + ": " + CVodeGetReturnFlagName(flag) + ")");
  }
}

}  // namespace

HoseModel::HoseModel(const HoseParams& params, const FlightCondition& cond,
                     const Vector3d& mount_T, double rtol, double atol, Integrator method)
    : p_(params), c_(cond), mount_(mount_T), n_(params.links), rtol_(rtol), atol_(atol), rate_atol_(atol),
      method_(method),
      w_(std::make_unique<Work>()) {
  p_.validate();
  if (!(c_.speed_mps > 0 && c_.density_kgpm3 > 0 && c_.viscosity_pas > 0)) {
    throw std::invalid_argument("hose model: flight condition needs speed, density, viscosity > 0");
  }
  if (!(rtol > 0 && atol > 0)) throw std::invalid_argument("hose model: rtol, atol must be > 0");
  l_ = p_.hose_length_m / n_;
  m_.assign(n_, p_.line_density_kgpm * l_);
  m_[n_ - 1] = 0.5 * p_.line_density_kgpm * l_ + p_.drogue_mass_kg;
  // Constants of the right-hand side (computed once, not per evaluation).
  inv_l_ = 1.0 / l_;
  const double g = p_.gravity ? c_.gravity_mps2 : 0.0;
  for (int i = 0; i < n_; ++i) {
    inv_m_.push_back(1.0 / m_[i]);
    mg_.push_back(m_[i] * g);
  }
  {
    const double rho = c_.density_kgpm3, r = 0.5 * p_.hose_diameter_m;
    const double nu = c_.viscosity_pas / rho;  // kinematic viscosity
    re_per_speed_ = p_.hose_diameter_m / nu;
    kf_ = rho * M_PI * r * l_;
    kn_ = rho * r * l_ * p_.hose_normal_drag_factor;
    kd_ = 0.5 * rho * M_PI * p_.drogue_radius_m * p_.drogue_radius_m * p_.drogue_cd * p_.drogue_drag_factor;
    // The identified wind force: rho S C V along x, q S C_beta / V = 1/2 rho S C_beta V across.
    kw_axial_ = 2.0 * kd_ * c_.speed_mps;
    kw_side_ = 0.5 * rho * M_PI * p_.drogue_radius_m * p_.drogue_radius_m * p_.drogue_side_force_slope * c_.speed_mps;
  }
  Work& w = *w_;
  w.model = this;
  for (auto* vv : {&w.n, &w.e1, &w.e2, &w.nd, &w.ndd0, &w.q, &w.acc}) vv->resize(n_ + 1);
  w.p.resize(n_ + 1);
  w.v.resize(n_ + 1);
  for (auto* vv : {&w.lo, &w.di, &w.up, &w.rhs, &w.ten, &w.inv_c2sq}) vv->resize(n_ + 2);
  check_flag(SUNContext_Create(nullptr, &w.ctx), "SUNContext_Create");
  w.y = N_VNew_Serial(state_size(), w.ctx);
  // Optimised vector kernels (same arithmetic) before anything clones the template.
  if (w.y) use_fast_serial_ops(w.y);
  w.mem = CVodeCreate(method == Integrator::Bdf ? CV_BDF : CV_ADAMS, w.ctx);
  if (method == Integrator::AdamsFixedPoint) {
    w.NLS = SUNNonlinSol_FixedPoint(w.y, 0, w.ctx);
  } else {
    w.A = SUNDenseMatrix(state_size(), state_size(), w.ctx);
    w.LS = SUNLinSol_Dense(w.y, w.A, w.ctx);
  }
  if (!w.y || !w.mem || (!w.NLS && (!w.A || !w.LS))) {
    throw std::runtime_error("hose model: SUNDIALS allocation failed");
  }
  x_ = Eigen::VectorXd::Zero(state_size());
}

HoseModel::~HoseModel() = default;

void HoseModel::loads(const std::vector<Vector3d>& p, const std::vector<Vector3d>& v,
                      const std::vector<Vector3d>& n, const HoseInputs& in,
                      std::vector<Vector3d>& q, Vector3d* bow, Vector3d* contact) const {
  // q[i], i = 1..N: load on node i. Constant factors (kf_, kn_, kd_, re_per_speed_, g_)
  // are computed once in the constructor.
  for (int i = 1; i <= n_; ++i) q[i] = Vector3d(0.0, 0.0, mg_[i - 1]);
  const size_t nw = in.wind_T.size();
  const Vector3d* wt = in.wind_T.data();
  if (p_.aerodynamics) {
    const Vector3d vt(c_.speed_mps, 0.0, 0.0);
    Vector3d w_prev = nw == 0 ? Vector3d::Zero() : wt[0];  // wind at node i - 1 (mount: node 1's)
    for (int i = 1; i <= n_; ++i) {
      const Vector3d w_i = nw == 0 ? Vector3d::Zero() : (nw == 1 ? wt[0] : wt[i - 1]);
      // velocity of the link's mid-point relative to the air
      const Vector3d vr = vt + 0.5 * (v[i - 1] + v[i]) - 0.5 * (w_prev + w_i);
      w_prev = w_i;
      const double vax = vr.dot(n[i]);
      const Vector3d vn = vr - vax * n[i];
      const double svn = vn.norm(), sax = std::abs(vax);
      Vector3d f = Vector3d::Zero();
      if (sax > 1e-12) f -= (kf_ * skin_friction_coefficient(sax * re_per_speed_) * sax * vax) * n[i];
      if (svn > 1e-12) f -= (kn_ * normal_drag_coefficient(svn * re_per_speed_) * svn) * vn;
      const Vector3d hf = 0.5 * f;
      q[i] += hf;
      if (i > 1) q[i - 1] += hf;
    }
    const Vector3d wd = in.drogue_wind_T ? *in.drogue_wind_T : (nw == 0 ? Vector3d::Zero() : (nw == 1 ? wt[0] : wt[n_ - 1]));
    if (p_.drogue_wind_force == DrogueWindForce::Identified) {
      // drag from the drogue's motion through the air at rest, plus the linear wind force
      const Vector3d vr = vt + v[n_];
      q[n_] -= (kd_ * vr.norm()) * vr;
      q[n_] += Vector3d(kw_axial_ * wd.x(), kw_side_ * wd.y(), kw_side_ * wd.z());
    } else {
      const Vector3d vr = vt + v[n_] - wd;
      q[n_] -= (kd_ * vr.norm()) * vr;
    }
  }
  q[n_] += in.drogue_force_T;
  Vector3d fb = Vector3d::Zero();
  if (in.forebody_T) {
    const Eigen::Matrix3d& R = in.forebody_R_TB;
    fb = in.bow_wave_scale * (R * aar::physics::bow_wave_force(R.transpose() * (p[n_] - *in.forebody_T)));
    q[n_] += fb;
  }
  if (bow) *bow = fb;
  Vector3d fc = Vector3d::Zero();
  if (in.capture) {
    const auto& c = *in.capture;
    const double dt = w_->t - c.t0;
    const Vector3d d = p[n_] - (c.tip_T + dt * c.tip_velocity_T);
    const Vector3d dv = v[n_] - c.tip_velocity_T;
    fc = Vector3d(0.0, -c.stiffness_npm * d.y() - c.damping_nspm * dv.y(),
                  -c.stiffness_npm * d.z() - c.damping_nspm * dv.z());
    q[n_] += fc;
  }
  if (contact) *contact = fc;
}

void HoseModel::derivative(const double* x, double* xdot, const HoseInputs& in) const {
  Work& w = *w_;
  const int N = n_;
  const double* ang = x;
  const double* rate = x + 2 * N;
  w.p[0] = mount_;
  w.v[0].setZero();
  w.acc[0].setZero();
  for (int i = 1; i <= N; ++i) {
    const double t1 = ang[2 * (i - 1)], t2 = ang[2 * (i - 1) + 1];
    const double w1 = rate[2 * (i - 1)], w2 = rate[2 * (i - 1) + 1];
    const double c1 = std::cos(t1), s1 = std::sin(t1), c2 = std::cos(t2), s2 = std::sin(t2);
    const double c1c2 = c1 * c2, s1c2 = s1 * c2, c1s2 = c1 * s2, s1s2 = s1 * s2;
    w.n[i] = Vector3d(c1c2, s2, -s1c2);
    w.e1[i] = Vector3d(-s1c2, 0.0, -c1c2);  // dn/dt1, |e1| = c2
    w.e2[i] = Vector3d(-c1s2, c2, s1s2);    // dn/dt2, |e2| = 1
    w.inv_c2sq[i] = 1.0 / (c2 * c2);
    w.nd[i] = w1 * w.e1[i] + w2 * w.e2[i];
    const double ww = w1 * w1 + w2 * w2, wx = 2.0 * w1 * w2;
    w.ndd0[i] = Vector3d(-c1c2 * ww + s1s2 * wx, -s2 * w2 * w2, s1c2 * ww + c1s2 * wx);
    w.p[i] = w.p[i - 1] - l_ * w.n[i];
    w.v[i] = w.v[i - 1] - l_ * w.nd[i];
  }
  loads(w.p, w.v, w.n, in, w.q, nullptr);
  // Tridiagonal system for T_1..T_N (rows i = 1..N, arrays indexed by i).
  for (int i = 1; i <= N; ++i) {
    const double im = inv_m_[i - 1];
    double diag = -im;
    double r = -l_ * w.nd[i].squaredNorm() + w.n[i].dot(w.q[i]) * im;
    if (i > 1) {
      const double imp = inv_m_[i - 2];
      diag -= imp;
      w.lo[i] = w.n[i - 1].dot(w.n[i]) * imp;
      r -= w.n[i].dot(w.q[i - 1]) * imp;
    } else {
      w.lo[i] = 0.0;
    }
    w.up[i] = (i < N) ? w.n[i].dot(w.n[i + 1]) * im : 0.0;
    w.di[i] = diag;
    w.rhs[i] = r;
  }
  // Thomas algorithm (the matrix is symmetric, negative definite, diagonally dominant);
  // di[] holds the reciprocal pivots after the forward sweep.
  w.di[1] = 1.0 / w.di[1];
  for (int i = 2; i <= N; ++i) {
    const double f = w.lo[i] * w.di[i - 1];
    w.di[i] = 1.0 / (w.di[i] - f * w.up[i - 1]);
    w.rhs[i] -= f * w.rhs[i - 1];
  }
  w.ten[N] = w.rhs[N] * w.di[N];
  for (int i = N - 1; i >= 1; --i) w.ten[i] = (w.rhs[i] - w.up[i] * w.ten[i + 1]) * w.di[i];
  w.ten[N + 1] = 0.0;
  for (int i = 1; i <= N; ++i) {
    Vector3d f = w.ten[i] * w.n[i] + w.q[i];
    if (i < N) f -= w.ten[i + 1] * w.n[i + 1];
    w.acc[i] = f * inv_m_[i - 1];
  }
  for (int i = 1; i <= N; ++i) {
    const Vector3d ndd = (w.acc[i - 1] - w.acc[i]) * inv_l_ - w.ndd0[i];
    xdot[2 * (i - 1)] = rate[2 * (i - 1)];
    xdot[2 * (i - 1) + 1] = rate[2 * (i - 1) + 1];
    xdot[2 * N + 2 * (i - 1)] = w.e1[i].dot(ndd) * w.inv_c2sq[i];
    xdot[2 * N + 2 * (i - 1) + 1] = w.e2[i].dot(ndd);
  }
}

HoseSnapshot HoseModel::snapshot(const Eigen::VectorXd& x, const HoseInputs& in) const {
  if (x.size() != state_size()) throw std::invalid_argument("hose model: state size mismatch");
  Eigen::VectorXd xd(state_size());
  w_->t = t_;
  derivative(x.data(), xd.data(), in);  // fills the scratch (positions, tensions)
  const Work& w = *w_;
  HoseSnapshot s;
  s.p_T = w.p;
  s.v_T = w.v;
  s.tension_N.assign(w.ten.begin() + 1, w.ten.begin() + 1 + n_);
  std::vector<Vector3d> q(n_ + 1);
  loads(w.p, w.v, w.n, in, q, &s.bow_wave_T, &s.contact_T);
  return s;
}

Eigen::VectorXd HoseModel::equilibrium(const HoseInputs& in) const {
  const int N = n_;
  std::vector<Vector3d> n(N + 2, Vector3d::Zero()), p(N + 1, mount_), v(N + 1, Vector3d::Zero());
  std::vector<Vector3d> q(N + 1);
  HoseInputs still = in;
  still.forebody_T.reset();
  still.capture.reset();
  // Loads on node i with every link direction known except possibly n_i: evaluated by
  // loads() with the current guesses (positions do not enter without the bow wave).
  Vector3d tension_next = Vector3d::Zero();  // T_(i+1) n_(i+1)
  // Initial guess: every link straight aft.
  for (int i = 1; i <= N; ++i) n[i] = Vector3d(1, 0, 0);
  for (int i = N; i >= 1; --i) {
    if (i < N) n[i] = n[i + 1];
    Vector3d prev = n[i];
    bool ok = false;
    for (int it = 0; it < 200; ++it) {
      loads(p, v, n, still, q, nullptr);
      const Vector3d f = tension_next - q[i];
      const double fn = f.norm();
      if (!(fn > 1e-9)) {
        throw std::runtime_error("hose equilibrium: zero tension at link " + std::to_string(i) +
                                 " (the loads on the hose beyond it cancel); no static solution");
      }
      n[i] = f / fn;
      if ((n[i] - prev).norm() < 1e-14) {
        ok = true;
        break;
      }
      prev = n[i];
    }
    if (!ok) throw std::runtime_error("hose equilibrium: link " + std::to_string(i) + " did not converge");
    loads(p, v, n, still, q, nullptr);
    tension_next = tension_next - q[i];
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(state_size());
  for (int i = 1; i <= N; ++i) {
    x[2 * (i - 1)] = std::atan2(-n[i].z(), n[i].x());
    x[2 * (i - 1) + 1] = std::asin(std::max(-1.0, std::min(1.0, n[i].y())));
  }
  return x;
}

void HoseModel::set_state(const Eigen::VectorXd& x, double t) {
  if (x.size() != state_size() || !x.allFinite()) {
    throw std::invalid_argument("hose model: set_state needs " + std::to_string(state_size()) +
                                " finite values");
  }
  x_ = x;
  t_ = t;
  Work& w = *w_;
  std::copy(x.data(), x.data() + state_size(), N_VGetArrayPointer(w.y));
  if (!w.initialized) {
    check_flag(CVodeInit(w.mem, hose_rhs, t, w.y), "CVodeInit");
    apply_tolerances();
    if (w.NLS) {
      check_flag(CVodeSetNonlinearSolver(w.mem, w.NLS), "CVodeSetNonlinearSolver");
    } else {
      check_flag(CVodeSetLinearSolver(w.mem, w.LS, w.A), "CVodeSetLinearSolver");
    }
    check_flag(CVodeSetUserData(w.mem, w_.get()), "CVodeSetUserData");
    check_flag(CVodeSetMaxNumSteps(w.mem, 20000), "CVodeSetMaxNumSteps");
    w.initialized = true;
  } else {
    check_flag(CVodeReInit(w.mem, t, w.y), "CVodeReInit");
  }
}

void HoseModel::set_rate_tolerance(double atol_rate) {
  if (!(atol_rate > 0)) throw std::invalid_argument("hose model: the rate tolerance must be > 0");
  rate_atol_ = atol_rate;
  if (w_->initialized) apply_tolerances();
}

void HoseModel::apply_tolerances() {
  Work& w = *w_;
  if (rate_atol_ == atol_) {
    check_flag(CVodeSStolerances(w.mem, rtol_, atol_), "CVodeSStolerances");
    return;
  }
  if (!w.atol_v) w.atol_v = N_VClone(w.y);
  double* a = N_VGetArrayPointer(w.atol_v);
  for (int i = 0; i < state_size(); ++i) a[i] = i < 2 * n_ ? atol_ : rate_atol_;
  check_flag(CVodeSVtolerances(w.mem, rtol_, w.atol_v), "CVodeSVtolerances");
}

void HoseModel::advance(double t_end, const HoseInputs& in) {
  Work& w = *w_;
  if (!w.initialized) throw std::logic_error("hose model: advance() before set_state()");
  if (!(t_end > t_)) return;
  w.in = &in;
  check_flag(CVodeSetStopTime(w.mem, t_end), "CVodeSetStopTime");
  double tret = t_;
  const int flag = CVode(w.mem, t_end, w.y, &tret, CV_NORMAL);
  w.in = nullptr;
  check_flag(flag, "CVode");
  const double* y = N_VGetArrayPointer(w.y);
  for (int i = 0; i < state_size(); ++i) {
    if (!std::isfinite(y[i])) throw std::runtime_error("hose model: state became non-finite");
    x_[i] = y[i];
  }
  t_ = tret;
}

std::vector<Vector3d> HoseModel::positions(const Eigen::VectorXd& x) const {
  std::vector<Vector3d> p(n_ + 1);
  p[0] = mount_;
  for (int i = 1; i <= n_; ++i) {
    const double t1 = x[2 * (i - 1)], t2 = x[2 * (i - 1) + 1];
    p[i] = p[i - 1] - l_ * Vector3d(std::cos(t1) * std::cos(t2), std::sin(t2),
                                    -std::sin(t1) * std::cos(t2));
  }
  return p;
}

double HoseModel::chord_angle(const Eigen::VectorXd& x) const {
  const auto p = positions(x);
  const Vector3d d = p[n_] - p[0];
  return std::atan2(d.z(), std::hypot(d.x(), d.y()));
}

double HoseModel::kinetic_energy(const Eigen::VectorXd& x) const {
  Vector3d v = Vector3d::Zero();
  double e = 0.0;
  for (int i = 1; i <= n_; ++i) {
    const double t1 = x[2 * (i - 1)], t2 = x[2 * (i - 1) + 1];
    const double w1 = x[2 * n_ + 2 * (i - 1)], w2 = x[2 * n_ + 2 * (i - 1) + 1];
    const double c1 = std::cos(t1), s1 = std::sin(t1), c2 = std::cos(t2), s2 = std::sin(t2);
    const Vector3d nd = w1 * Vector3d(-s1 * c2, 0.0, -c1 * c2) + w2 * Vector3d(-c1 * s2, c2, s1 * s2);
    v -= l_ * nd;
    e += 0.5 * m_[i - 1] * v.squaredNorm();
  }
  return e;
}

double HoseModel::potential_energy(const Eigen::VectorXd& x) const {
  const auto p = positions(x);
  double e = 0.0;
  for (int i = 1; i <= n_; ++i) e -= m_[i - 1] * c_.gravity_mps2 * p[i].z();
  return e;
}

long HoseModel::rhs_evaluations() const {
  long n = 0;
  if (w_->initialized) CVodeGetNumRhsEvals(w_->mem, &n);
  return n;
}

long HoseModel::internal_steps() const {
  long n = 0;
  if (w_->initialized) CVodeGetNumSteps(w_->mem, &n);
  return n;
}

HoseModel::Stats HoseModel::stats() const {
  Stats s;
  if (!w_->initialized) return s;
  void* m = w_->mem;
  CVodeGetNumSteps(m, &s.steps);
  CVodeGetNumRhsEvals(m, &s.rhs_evals);
  CVodeGetNumErrTestFails(m, &s.err_test_fails);
  CVodeGetNumNonlinSolvIters(m, &s.nonlin_iters);
  CVodeGetNumNonlinSolvConvFails(m, &s.nonlin_conv_fails);
  CVodeGetLastOrder(m, &s.last_order);
  CVodeGetLastStep(m, &s.last_step);
  return s;
}

long HoseModel::jacobian_evaluations() const {
  long n = 0;
  if (w_->initialized && w_->LS) CVodeGetNumJacEvals(w_->mem, &n);
  return n;
}

}  // namespace aar::tanker
