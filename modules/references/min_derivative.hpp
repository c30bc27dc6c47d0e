#pragma once
// Minimum-derivative piecewise polynomials in the knot-derivative form of Richter, Bry & Roy (ISRR 2013).
//
// N segments with durations T_i [s]; on segment i a polynomial of degree 2k-1 in tau = (t - t_i) / T_i. The
// variables are the derivatives d_{i,r} = d^r p / dt^r at knot i, r = 0..k-1 (row i*k + r of a knot matrix, one
// column per independent axis). With A the map from coefficients to the endpoint tau-derivatives and
// Q the Gram matrix of the k-th tau-derivative on [0, 1],
//   J_i = T_i^(1-2k) (S_i d)^T A^-T Q A^-1 (S_i d),   S_i = diag(T_i^r, T_i^r)  (t- to tau-derivatives)
// is the integral of the squared k-th time derivative over the segment; J = sum_i J_i = d^T H d. Positions at all
// knots and derivatives 1..k-1 at the two end knots are fixed; the interior derivatives 1..k-1 are free and
// optimal at H_PP d_P = -H_PF d_F. Times are normalised by their mean before the solve so that H stays well
// conditioned for any overall duration. Set-up time only: allocates.
#include <vector>

#include <Eigen/Dense>

namespace agi {

/// m! / (m - r)!: the factor of tau^(m-r) in the r-th derivative of tau^m.
inline double fallingFactorial(int m, int r) {
  double f = 1.0;
  for (int i = 0; i < r; ++i) f *= static_cast<double>(m - i);
  return f;
}

class MinimumDerivativeSolver {
 public:
  /// k = 3 minimises jerk (quintic segments), k = 4 snap (septic segments).
  explicit MinimumDerivativeSolver(int k);
  int k() const { return k_; }

  /// True if row i*k + r of an N-segment knot matrix is a free variable.
  static bool isFree(int knot, int r, int segments) { return r >= 1 && knot > 0 && knot < segments; }
  /// Knot matrix ((N+1) k x D) with the free rows replaced by their optimum; fixed rows are copied.
  Eigen::MatrixXd solve(const std::vector<double>& segment_times, const Eigen::MatrixXd& knots) const;
  /// J summed over the columns for the given knot derivatives [unit^2 / s^(2k-1)].
  double cost(const std::vector<double>& segment_times, const Eigen::MatrixXd& knots) const;
  /// Coefficients (2k x D) in tau of a segment of duration T from its knot rows (2k x D: start then end knot).
  Eigen::MatrixXd coefficients(double segment_time, const Eigen::MatrixXd& endpoint_derivatives) const;

 private:
  Eigen::MatrixXd hessian(const std::vector<double>& normalised_times) const;

  int k_;
  Eigen::MatrixXd a_inverse_;  ///< 2k x 2k: tau-derivatives at both ends -> coefficients
  Eigen::MatrixXd h_tau_;      ///< 2k x 2k: A^-T Q A^-1, cost of one unit-time segment
};

}  // namespace agi
