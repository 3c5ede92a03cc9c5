#pragma once
// Initial value estimator of the ILC (paper section 3.4, Eqs. 17-22) and the transfer of
// learned offsets between refuelling conditions. DDS-free.
//
// Eq. 20/21: r_bow^(0) = Delta p_dr0 = l_h / (mbar g) R_L/F(theta0) Delta F_bar, computed with
// aar::physics::pendulum_offset (common/include/aar/physics/pendulum.h; theta0 at the
// condition from the pendulum's drag scaling). Eq. 22: Delta F_bar is proportional to the
// dynamic pressure 1/2 rho V^2, so the force known at a reference condition (the CFD
// value, paper: [50, 50, -70] N at 120 m/s, 3000 m) is scaled to the run's condition first.
//
// Transfer of a learned r_bow from condition a to condition b ("the learning result ...
// can be extended to any other refuelling conditions through Eqs. (20)-(22)"): Eq. 20 is
// not invertible (R_L/F has rank 2: a force along the hose moves the pendulum drogue
// nowhere), so the force at a is the one nearest the scaled CFD prior that reproduces
// the learned offset:
//   F_a = F_prior(a) + J_a^+ (r_a - J_a F_prior(a)),    J = d(Delta p)/d(Delta F) (Eq. 19)
//   r_b = J_b (q_b / q_a) F_a + (q_b / q_a) (r_a - J_a F_a)
// (the part of r_a the pendulum cannot explain, e.g. a constant receiver error, is scaled
// by dynamic pressure too). With a = b it returns r_a exactly; an r_a equal to the
// estimator's value at a maps to the estimator's value at b.
// r_off (Strategy 2: the receiver's own lag and bias at the drogue) is scaled by q_b / q_a
// (an assumption: the paper gives no rule for it).
#include <Eigen/Core>

#include "aar/physics/pendulum.h"

namespace aar::guidance {

struct Condition {
  double speed_mps = 120.0;       // V_T [m/s]
  double density_kgpm3 = 0.909;   // rho [kg/m^3]
  double dynamic_pressure() const { return 0.5 * density_kgpm3 * speed_mps * speed_mps; }
};

struct EstimatorParams {
  physics::PendulumParams pendulum;                         // hose-drogue data, reference condition
  Eigen::Vector3d bow_force_ref_n{50.0, 50.0, -70.0};       // Delta F_bar at the reference condition [N]
};

/// The reference condition of p (pendulum.ref_speed_mps, ref_density_kgpm3).
Condition reference_condition(const EstimatorParams& p);
/// Delta F_bar at condition c (Eq. 22) [N].
Eigen::Vector3d bow_force_at(const EstimatorParams& p, const Condition& c);
/// Eq. 19 Jacobian d(Delta p_dr)/d(Delta F) at condition c [m/N].
Eigen::Matrix3d offset_jacobian(const EstimatorParams& p, const Condition& c);
/// Eqs. 20-22: r_bow^(0) at condition c [m], drogue frame.
Eigen::Vector3d initial_bow_offset(const EstimatorParams& p, const Condition& c);
/// Learned r_bow at a -> r_bow at b (see above) [m].
Eigen::Vector3d transfer_bow_offset(const EstimatorParams& p, const Eigen::Vector3d& r_bow_a,
                                    const Condition& a, const Condition& b);
/// Learned r_off at a -> r_off at b, scaled by dynamic pressure [m].
Eigen::Vector3d transfer_tracking_offset(const Eigen::Vector3d& r_off_a, const Condition& a,
                                         const Condition& b);

}  // namespace aar::guidance
