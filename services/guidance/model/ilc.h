#pragma once
// Iterative learning control laws of the paper (Dai, Quan, Ren, Cai, "Iterative learning
// control and initial value estimation for probe-drogue autonomous aerial refueling of
// UAVs", Aerospace Science and Technology, 2018; sections 3.1-3.3). DDS-free.
//
// All vectors in the drogue frame D (x forward, y right, z down), metres. One docking
// attempt k ends at the terminal time T^(k) (Eq. 2, first crossing of Delta x = 0) with
// the terminal error Delta p^(k) = p_dr(T) - p_pr(T) (Eq. 1). Between attempts:
//
//   Strategy 1 (Eq. 7):   r_pr(t) = r_bow                      fixed aim point
//              (Eq. 8):   r_bow^(k) = r_bow^(k-1) + K_p Delta p^(k-1)
//   Strategy 2 (Eq. 13):  r_pr(t) = p_dr(t) + r_off            tracks the live drogue
//              (Eq. 14):  r_off^(k) = r_off^(k-1) + K_p' Delta p^(k-1)
//   Strategy 3 (Eq. 16):  r_pr(t) = r_bow            while Delta x(t) > x_a
//                         r_pr(t) = p_dr(t) + r_off  while 0 <= Delta x(t) <= x_a
//              both terms learn from the same Delta p (Eqs. 8 and 14; the paper gives no
//              separate law for Strategy 3).
//   Gains: diagonal, 0 < k_pi <= 1 (Eqs. 9 and 15); anything else is refused.
//
// Implementation choice (documented in the README): the fixed aim point is taken
// relative to the drogue equilibrium observed at standby, p_eq (section 4.2, step 1), i.e.
// Eq. 7 is applied as r_pr = p_eq + r_bow, so that r_bow is the bow-wave offset of the
// drogue (what Eq. 21 initialises it with) and slowly varying non-random disturbances
// (prevailing wind, wake) are taken out by the observation. With p_eq = 0 it is Eq. 7
// literally. Only the lateral and vertical (y, z) components of the aim are used by the
// docking cycle; x follows the approach ramp.
//
// Terminal-model convergence (paper Eqs. 3, 4, 23; derived again here from Eqs. 8, 23-26):
//   Strategy 1: Delta p^(k) = (I - M_1)^-1 (I - M_1 - K_p) Delta p^(k-1) + noise, i.e. per
//     axis the rate is 1 - k_pi / (1 - m_i) (M_1 = diag(m_i), m_i < 0). Note: the paper's
//     printed Eq. 28, A = (I - M_1 + K_p)^-1 (I - M_1), is the rate of the non-causal law
//     r^(k) = r^(k-1) + K_p Delta p^(k); both are < 1 under Eq. 9.
//   Strategy 2: Delta p^(k) = (I - K_p') Delta p^(k-1) + w_pr^(k) - w_pr^(k-1) (Eq. 36).
#include <Eigen/Core>

#include <string>

namespace aar::guidance {

struct IlcParams {
  int strategy = 2;                                      // 1, 2 or 3
  Eigen::Vector3d kp = Eigen::Vector3d::Constant(0.8);   // diag(K_p), 0 < k <= 1
  double xa_m = 1.0;                                     // Strategy 3 switch distance x_a [m], > 0
};

/// Throws std::invalid_argument naming `where` (e.g. "receivers[0].guidance") when the
/// strategy is not 1-3, a gain is outside (0, 1] (Eqs. 9, 15), or x_a <= 0 for Strategy 3.
void validate(const IlcParams& p, const std::string& where);

class IlcLaw {
 public:
  /// r_bow0: initial r_dr,bow (Eq. 21, or zero); r_off0: initial r_dr,off. Validates p.
  IlcLaw(const IlcParams& p, const Eigen::Vector3d& r_bow0, const Eigen::Vector3d& r_off0,
         const std::string& where = "guidance");

  struct Aim {
    Eigen::Vector3d point;  // [m] D, r_pr(t)
    bool tracking;          // true: the live-drogue branch (Eq. 13 / lower Eq. 16) is active
  };
  /// r_pr(t) for the current relative distance dx = Delta x(t) [m], the observed
  /// equilibrium p_eq and the live drogue position p_dr (drogue frame).
  Aim aim(double dx, const Eigen::Vector3d& p_eq, const Eigen::Vector3d& p_dr) const;

  /// The update of Eq. 8 / Eq. 14 with the terminal error dp_T = Delta p(T). Throws
  /// std::invalid_argument if dp_T is not finite (a NaN must never enter the learning).
  void learn(const Eigen::Vector3d& dp_T);

  const Eigen::Vector3d& r_bow() const { return r_bow_; }
  const Eigen::Vector3d& r_off() const { return r_off_; }
  const IlcParams& params() const { return p_; }
  int updates() const { return updates_; }

 private:
  IlcParams p_;
  Eigen::Vector3d r_bow_, r_off_;
  int updates_ = 0;
};

}  // namespace aar::guidance
