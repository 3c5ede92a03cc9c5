#include "riccati.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

namespace aar::receiver {

namespace {

// Solves A' X + X A + C = 0 (Lyapunov) by vectorisation: (I (x) A' + A' (x) I) vec X = -vec C.
Eigen::MatrixXd lyap(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n * n, n * n);
  const Eigen::MatrixXd At = A.transpose();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      // vec index of X(r, c) is c*n + r. (A'X)(r,c) = sum_k At(r,k) X(k,c);
      // (X A)(r,c) = sum_k X(r,k) A(k,c).
      M.block(j * n, j * n, n, n).noalias() += (i == j ? At : Eigen::MatrixXd::Zero(n, n));
      M.block(j * n, i * n, n, n).diagonal().array() += A(i, j);
    }
  Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(C.data(), n * n);
  Eigen::VectorXd x = M.partialPivLu().solve(-c);
  Eigen::MatrixXd X = Eigen::Map<Eigen::MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

}  // namespace

double care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd G = B * R.llt().solve(B.transpose());
  return (A.transpose() * P + P * A - P * G * P + Q).norm();
}

Eigen::MatrixXd solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const int n = static_cast<int>(A.rows());
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != B.cols() ||
      R.cols() != B.cols())
    throw std::invalid_argument("solve_care: inconsistent matrix sizes");
  Eigen::LLT<Eigen::MatrixXd> rl(R);
  if (rl.info() != Eigen::Success) throw std::invalid_argument("solve_care: R is not positive definite");
  const Eigen::MatrixXd G = B * rl.solve(B.transpose());
  Eigen::MatrixXd Z(2 * n, 2 * n);
  Z << A, -G, -Q, -A.transpose();
  // Matrix sign function with determinant scaling.
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    const double logdet = lu.matrixLU().diagonal().array().abs().log().sum();
    const double c = std::exp(-logdet / (2.0 * n));
    const Eigen::MatrixXd Zn = 0.5 * (c * Z + lu.inverse() / c);
    const double delta = (Zn - Z).norm() / Zn.norm();
    Z = Zn;
    if (delta < 1e-13) break;
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + I;
  rhs << -(Z.topLeftCorner(n, n) + I), -Z.bottomLeftCorner(n, n);
  Eigen::MatrixXd P = lhs.colPivHouseholderQr().solve(rhs);
  P = 0.5 * (P + P.transpose());
  // Newton-Kleinman refinement: (A - G P)' P+ + P+ (A - G P) + Q + P G P = 0.
  for (int it = 0; it < 4; ++it) {
    const Eigen::MatrixXd Ac = A - G * P;
    P = lyap(Ac, Q + P * G * P);
  }
  const Eigen::MatrixXd Ac = A - G * P;
  const double max_re = Ac.eigenvalues().real().maxCoeff();
  const double res = care_residual(A, B, Q, R, P);
  if (!(max_re < 0.0) || !(res <= 1e-6 * (1.0 + P.norm() * (1.0 + A.norm())))) {
    throw std::runtime_error("solve_care: no stabilising solution (max Re(eig(A - BK)) = " +
                             std::to_string(max_re) + ", residual " + std::to_string(res) +
                             "); check stabilisability/detectability of the design model");
  }
  return P;
}

Eigen::MatrixXd lqr_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd P = solve_care(A, B, Q, R);
  return R.llt().solve(B.transpose() * P);
}

}  // namespace aar::receiver
