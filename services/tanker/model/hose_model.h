#pragma once
// Multi-link hose-drogue model (services/tanker/README.md "Sources" and "Calibration").
//
// Frame T: tanker axes (x forward, y right, z down), origin at the tanker reference
// point. The tanker flies straight and level at constant speed, so T is inertial and
// the hose's motion is written in T; the air moves past at -V_T x (plus wind).
//
// Hose: N rigid links of length l = l_h / N joined by ball joints, link 1 fixed to the
// mount p_0. Link i has unit vector n_i = [cos t1 cos t2, sin t2, -sin t1 cos t2] (t1:
// angle below the horizontal, t2: angle to the x-z plane) and node i is at
// p_i = p_(i-1) - l n_i. Masses are lumped at the nodes: m_i = rho_h l (i < N),
// m_N = rho_h l / 2 + m_d (the drogue). Node dynamics (massless rigid links):
//   m_i a_i = T_i n_i - T_(i+1) n_(i+1) + Q_i,   T_(N+1) = 0,
// and the length constraints n_i . (a_(i-1) - a_i) = -l |dn_i/dt|^2 give a symmetric
// tridiagonal system for the tensions T_i, solved (Thomas algorithm) at every
// derivative evaluation; the angle accelerations follow by projecting
// (a_(i-1) - a_i) / l minus the velocity terms of d^2 n_i/dt^2 on dn/dt1, dn/dt2.
// State (4N): [t1_1, t2_1, ..., t1_N, t2_N, w1_1, w2_1, ..., w1_N, w2_N].
//
// Loads Q_i: gravity m_i g z; half of each adjacent link's aerodynamic force; at the
// drogue its drag and the external forces. With v_r the velocity of a link (mid-point)
// relative to the air (V_T x + link motion - wind), v_t = v_r . n, v_n = v_r - v_t n:
//   skin friction  -rho pi r l C_f |v_t| v_t n,   normal drag  -rho r l C_d |v_n| v_n,
//   C_f = 4.6409 Re^-0.667 (Re <= 1e4), 0.0464 Re^-0.1667 (Re <= 1e10), else 0.001,
//   C_d = 10 Re^-0.801 (Re <= 1), 10 Re^-0.408 (Re <= 180), 1.2 (Re <= 4e5),
//         0.002128 Re^0.352 (Re <= 4e6), else 0.45   (the laws of the paper's
//         group's published simulation: README "Sources"),
// with Re = |v| D_h / nu built on the hose diameter and the component's speed, and
// nu = mu / rho the KINEMATIC viscosity (mu from Sutherland's law at the ambient
// temperature: 1.69e-5 Pa s at 3000 m ISA, nu = 1.86e-5 m^2/s). Drogue drag:
//   -1/2 rho |v_r| v_r pi R^2 C_d k_d,   and the hose normal drag carries a factor k_n.
// Calibration (two knobs, set once at Table 1's condition, kept for all others):
// with every value of Table 1 at face value the chord angle is 15.4 deg (an independent
// static balance of the links: about 15.3) and a 50 N vertical force moves the drogue
// by 0.21 m, against the paper's 20.5 deg and 0.335 m (Table 3, 20 links). No single
// knob meets both: an effective drogue drag alone (k_d = 0.57 for 20.5 deg) leaves the
// hose's normal drag, which lifts the hose like a kite and stiffens it, so the offset
// stays at 0.22 m (-35 %). The hose's normal drag is therefore scaled by k_n = 0.25 (C_dn = 0.30
// instead of 1.2: the value of the same law's post-critical branch, Re 4e5-4e6) and
// the drogue drag by k_d (drogue_drag_factor), found by bisection for a 20.5 deg chord
// (kCalibratedDrogueDragFactor). Table 3's five rows then come out 8-10 % below the
// paper (tests/tanker/test_hose_model.cpp prints them).
//
// Integration: SUNDIALS CVODE, by default Adams-Moulton with fixed-point iteration (the
// hose is not stiff at these tolerances: about 0.06 ms of CPU per 10 ms step for 20
// links in turbulence; BDF with Newton and the dense linear solver (slower) is
// available as Integrator::Bdf / Adams), tolerances rtol/atol on the state (the rates'
// absolute tolerance separately with set_rate_tolerance), with the optimised vector
// kernels of fast_nvector.h, over each call of advance() with a stop time, so
// the right-hand side is never evaluated past the step (inputs are held constant over
// a step: zero-order hold, Jacobi coupling).
#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace aar::tanker {

/// Hose normal-drag factor k_n (see "Calibration" above).
constexpr double kCalibratedHoseNormalDragFactor = 0.25;
/// Drogue drag factor k_d that makes Table 1's equilibrium chord angle 20.5 deg with
/// the 20-link model and k_n above (bisection: test HoseEquilibrium.CalibrationBisection).
constexpr double kCalibratedDrogueDragFactor = 0.8245;

/// The drogue's cross-flow force derivative of the paper's group's simulation: the lateral
/// and vertical wind force q S C_beta (v_w, w_w) / V on S = pi R^2 (README "Wind on the drogue").
constexpr double kIdentifiedDrogueSideForceSlope = 0.3979;

/// How the wind acts on the drogue (README "Wind on the drogue").
enum class DrogueWindForce {
  /// The paper's group's law: the drogue's drag from its motion through the air mass at rest,
  /// plus the wind as the linear force [rho S C V u_w, q S C_beta v_w / V, q S C_beta w_w / V]
  /// (C = drogue_cd * drogue_drag_factor, V the flight speed).
  Identified,
  /// The default: the drag -1/2 rho |v_r| v_r S C along the air velocity relative to the
  /// drogue, wind included (the gust rotates the whole drag vector: cross-flow derivative C;
  /// Galilean invariant: a steady uniform wind is still air in the air's frame).
  RelativeWind,
};

struct HoseParams {
  int links = 20;                        // N
  double hose_length_m = 15.0;           // l_h (Table 1)
  double line_density_kgpm = 4.1;        // rho_h (Table 1)
  double hose_diameter_m = 0.0336;       // D_h (Table 1)
  double drogue_mass_kg = 39.5;          // m_d (Table 1)
  double drogue_radius_m = 0.35;         // R_dr (Table 1)
  double drogue_cd = 0.81;               // C_d (Table 1)
  double drogue_drag_factor = kCalibratedDrogueDragFactor;  // k_d (calibration)
  double hose_normal_drag_factor = kCalibratedHoseNormalDragFactor;  // k_n (calibration)
  DrogueWindForce drogue_wind_force = DrogueWindForce::RelativeWind;  // how wind acts on the drogue
  double drogue_side_force_slope = kIdentifiedDrogueSideForceSlope;  // C_beta [1/rad] (Identified)
  bool gravity = true;                   // switch gravity off (energy test)
  bool aerodynamics = true;              // switch all drag off (energy test)
  void validate() const;                 // throws std::invalid_argument
};

/// Steady flight condition of the tanker.
struct FlightCondition {
  double speed_mps = 120.0;              // V_T, true airspeed = ground speed (no mean wind)
  double density_kgpm3 = 0.909;          // rho
  double viscosity_pas = 1.694e-5;       // mu, dynamic viscosity [Pa s]
  double gravity_mps2 = 9.80665;
};

/// Inputs held constant over one step.
struct HoseInputs {
  /// Wind (air velocity over the ground, tanker axes = NED axes) [m/s] at nodes 1..N:
  /// empty = still air, size 1 = same wind everywhere, else size N (node i uses [i-1]).
  std::vector<Eigen::Vector3d> wind_T;
  /// Wind at the drogue centre [m/s]; nullopt: the wind of node N.
  std::optional<Eigen::Vector3d> drogue_wind_T;
  /// Constant external force on the drogue [N], tanker axes.
  Eigen::Vector3d drogue_force_T = Eigen::Vector3d::Zero();
  /// Bow wave: receiver forebody reference point in T [m]; the force is evaluated at
  /// the live drogue position inside the integration. nullopt: no bow wave.
  std::optional<Eigen::Vector3d> forebody_T;
  /// Receiver body axes -> T. The fit (bow_wave.h) is written in the receiver's own axes
  /// (README "Bow wave: frame"): F_T = R_TB f(R_TB^T (p_drogue - forebody_T)).
  Eigen::Matrix3d forebody_R_TB = Eigen::Matrix3d::Identity();
  double bow_wave_scale = 1.0;
  /// Contact (contact.h): while the probe holds the drogue, a spring-damper in the y-z
  /// plane of T pulls the drogue centre onto the probe tip, whose position moves with its
  /// velocity over the step: tip(t) = tip_T + tip_velocity_T (t - t0). nullopt: free drogue.
  struct Capture {
    Eigen::Vector3d tip_T = Eigen::Vector3d::Zero();           // [m] probe tip at t0
    Eigen::Vector3d tip_velocity_T = Eigen::Vector3d::Zero();  // [m/s] relative to the tanker
    double t0 = 0.0;                                           // [s]
    double stiffness_npm = 0.0;                                // [N/m]
    double damping_nspm = 0.0;                                 // [N s/m]
  };
  std::optional<Capture> capture;
};

/// Kinematics of the whole hose at one instant.
struct HoseSnapshot {
  std::vector<Eigen::Vector3d> p_T;      // node positions 0..N [m] (0 = mount)
  std::vector<Eigen::Vector3d> v_T;      // node velocities 0..N [m/s], relative to the tanker
  std::vector<double> tension_N;         // link tensions 1..N (index 0 = link 1) [N]
  Eigen::Vector3d bow_wave_T = Eigen::Vector3d::Zero();  // bow-wave force on the drogue [N]
  Eigen::Vector3d contact_T = Eigen::Vector3d::Zero();   // probe's contact force on the drogue [N]
};

/// CVODE method: BDF or Adams-Moulton with Newton iteration and the dense linear
/// solver, or Adams-Moulton with fixed-point (functional) iteration, no Jacobian.
enum class Integrator { Bdf, Adams, AdamsFixedPoint };

class HoseModel {
 public:
  HoseModel(const HoseParams& params, const FlightCondition& cond,
            const Eigen::Vector3d& mount_T, double rtol = 1e-6, double atol = 1e-8,
            Integrator method = Integrator::AdamsFixedPoint);
  ~HoseModel();
  HoseModel(const HoseModel&) = delete;
  HoseModel& operator=(const HoseModel&) = delete;

  int links() const { return n_; }
  int state_size() const { return 4 * n_; }
  const HoseParams& params() const { return p_; }
  const FlightCondition& condition() const { return c_; }
  const Eigen::Vector3d& mount_T() const { return mount_; }

  /// Static equilibrium for steady inputs (velocities zero), by marching from the
  /// drogue to the mount: T_i n_i = T_(i+1) n_(i+1) - Q_i, each link direction found
  /// by fixed-point iteration (its own drag depends on it). The bow wave (position
  /// dependent) is not included: use a settle with advance() for it. Returns a state.
  Eigen::VectorXd equilibrium(const HoseInputs& in) const;

  /// Absolute tolerance on the angular rates [rad/s] (default: atol, one scalar tolerance
  /// for the whole state, as before). The state mixes angles [rad] and rates [rad/s]; with
  /// atol 1e-8 on both, the rates are held about 100 times tighter than the angles' own
  /// accuracy implies, and every input change at a step boundary (wind, bow wave: zero-
  /// order hold) then costs two error-test failures and four tiny internal steps. A rate
  /// tolerance of atol x omega_max (omega_max about 100 rad/s, the fastest link mode)
  /// weights both parts by the same position error (README "Performance").
  void set_rate_tolerance(double atol_rate);
  double rate_tolerance() const { return rate_atol_; }

  /// Replace the state (angles, rates) at time t and restart the integrator.
  void set_state(const Eigen::VectorXd& x, double t);
  const Eigen::VectorXd& state() const { return x_; }
  double time() const { return t_; }

  /// Integrate from time() to t_end with inputs held constant. Throws
  /// std::runtime_error (with CVODE's flag) on failure or a non-finite state.
  void advance(double t_end, const HoseInputs& in);

  /// Kinematics, tensions and bow-wave force of a state for given inputs.
  HoseSnapshot snapshot(const Eigen::VectorXd& x, const HoseInputs& in) const;
  HoseSnapshot snapshot(const HoseInputs& in) const { return snapshot(x_, in); }

  /// State derivative (the right-hand side CVODE integrates).
  void derivative(const double* x, double* xdot, const HoseInputs& in) const;

  /// Kinetic energy relative to T, [J]; potential energy of gravity (z down), [J].
  double kinetic_energy(const Eigen::VectorXd& x) const;
  double potential_energy(const Eigen::VectorXd& x) const;

  /// Node positions (0..N) of a state [m], tanker axes.
  std::vector<Eigen::Vector3d> positions(const Eigen::VectorXd& x) const;
  /// Chord angle below the horizontal from the mount to the drogue [rad].
  double chord_angle(const Eigen::VectorXd& x) const;

  /// Statistics of the integrator (for performance logs).
  long rhs_evaluations() const;
  long internal_steps() const;
  long jacobian_evaluations() const;
  /// CVODE's counters since construction (cumulative over every set_state()).
  struct Stats {
    long steps = 0, rhs_evals = 0, err_test_fails = 0, nonlin_iters = 0, nonlin_conv_fails = 0;
    int last_order = 0;
    double last_step = 0.0;
  };
  Stats stats() const;

 struct Work;  // CVODE memory and scratch (defined in hose_model.cpp)

 private:
  HoseParams p_;
  FlightCondition c_;
  Eigen::Vector3d mount_;
  int n_;
  double l_;                    // link length
  std::vector<double> m_;       // node masses 1..N (index 0 = node 1)
  std::vector<double> inv_m_, mg_;  // 1 / m_i, m_i g (0 without gravity)
  double inv_l_ = 0.0;          // 1 / l
  double re_per_speed_ = 0.0;   // Re per m/s of speed: D_h / nu
  double kf_ = 0.0, kn_ = 0.0, kd_ = 0.0, kw_axial_ = 0.0, kw_side_ = 0.0;  // skin friction, normal and drogue drag factors
  double rtol_, atol_;
  double rate_atol_;            // absolute tolerance of the rates (default atol_)
  Integrator method_;
  Eigen::VectorXd x_;
  double t_ = 0.0;
  std::unique_ptr<Work> w_;     // CVODE memory and scratch

  void apply_tolerances();
  void loads(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& v,
             const std::vector<Eigen::Vector3d>& n, const HoseInputs& in,
             std::vector<Eigen::Vector3d>& q, Eigen::Vector3d* bow, Eigen::Vector3d* contact = nullptr) const;
};

/// Link aerodynamic coefficients (functions of the Reynolds number; README "Sources").
double skin_friction_coefficient(double re);
double normal_drag_coefficient(double re);

}  // namespace aar::tanker
