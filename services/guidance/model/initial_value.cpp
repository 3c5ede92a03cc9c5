#include "initial_value.h"

#include <Eigen/SVD>
#include <stdexcept>

namespace aar::guidance {

namespace {
void check(const Condition& c) {
  if (!(c.speed_mps > 0.0) || !(c.density_kgpm3 > 0.0))
    throw std::invalid_argument("initial value estimator: condition needs speed > 0 and density > 0");
}
}  // namespace

Condition reference_condition(const EstimatorParams& p) {
  return {p.pendulum.ref_speed_mps, p.pendulum.ref_density_kgpm3};
}

Eigen::Vector3d bow_force_at(const EstimatorParams& p, const Condition& c) {
  check(c);
  const Condition r = reference_condition(p);
  return physics::scale_by_dynamic_pressure(p.bow_force_ref_n, r.speed_mps, r.density_kgpm3,
                                            c.speed_mps, c.density_kgpm3);
}

Eigen::Matrix3d offset_jacobian(const EstimatorParams& p, const Condition& c) {
  check(c);
  // Eq. 19 is linear in Delta F: the columns are the offsets of unit forces.
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i)
    J.col(i) = physics::pendulum_offset(p.pendulum, Eigen::Vector3d::Unit(i), c.speed_mps,
                                        c.density_kgpm3);
  return J;
}

Eigen::Vector3d initial_bow_offset(const EstimatorParams& p, const Condition& c) {
  return physics::pendulum_offset(p.pendulum, bow_force_at(p, c), c.speed_mps, c.density_kgpm3);
}

Eigen::Vector3d transfer_bow_offset(const EstimatorParams& p, const Eigen::Vector3d& r_a,
                                    const Condition& a, const Condition& b) {
  if (!r_a.allFinite()) throw std::invalid_argument("transfer_bow_offset: r_bow is not finite");
  const Eigen::Matrix3d Ja = offset_jacobian(p, a);
  const Eigen::Matrix3d Jb = offset_jacobian(p, b);
  const Eigen::Vector3d prior = bow_force_at(p, a);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(Ja, Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.setThreshold(1e-9);
  const Eigen::Vector3d Fa = prior + svd.solve(r_a - Ja * prior);
  const double s = b.dynamic_pressure() / a.dynamic_pressure();
  return Jb * (s * Fa) + s * (r_a - Ja * Fa);
}

Eigen::Vector3d transfer_tracking_offset(const Eigen::Vector3d& r_off_a, const Condition& a,
                                         const Condition& b) {
  check(a);
  check(b);
  return r_off_a * (b.dynamic_pressure() / a.dynamic_pressure());
}

}  // namespace aar::guidance
