#pragma once
// Continuous-time algebraic Riccati equation (CARE)
//   A^T P + P A - P B R^-1 B^T P + Q = 0,  P = P^T >= 0,
// and the LQR gain K = R^-1 B^T P (u = -K x minimises the integral of x'Qx + u'Ru).
//
// Method: the matrix sign function of the Hamiltonian H = [A, -B R^-1 B'; -Q, -A']
// (Z <- (c Z + (c Z)^-1) / 2 with determinant scaling c = |det Z|^(-1/2n); Roberts 1971,
// Byers 1987), then P from the stable invariant subspace: [W12; W22 + I] P = -[W11 + I; W21]
// solved by least squares, followed by Newton-Kleinman refinement steps (Kleinman 1968)
// that solve Lyapunov equations by Kronecker vectorisation. Intended for the small
// systems of the autopilot (n <= ~20). Requires (A, B) stabilisable and (A, Q^1/2)
// detectable; throws std::runtime_error when the solution is not stabilising.
#include <Eigen/Core>

namespace aar::receiver {

Eigen::MatrixXd solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

/// K = R^-1 B^T P with P = solve_care(A, B, Q, R).
Eigen::MatrixXd lqr_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

/// Residual norm ||A'P + PA - PBR^-1B'P + Q||_F.
double care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

}  // namespace aar::receiver
