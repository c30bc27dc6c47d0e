#include "modules/references/min_derivative.hpp"

#include <gtest/gtest.h>

#include <random>

namespace agi {
namespace {

double derivative(const Eigen::MatrixXd& c, int col, double duration, int r, double tau) {
  double v = 0.0;
  for (int m = r; m < c.rows(); ++m) {
    double f = 1.0;
    for (int i = 0; i < r; ++i) f *= m - i;
    v += c(m, col) * f * std::pow(tau, m - r);
  }
  return v / std::pow(duration, r);
}

struct Problem {
  std::vector<double> times{1.2, 0.7, 1.9, 1.1};
  Eigen::MatrixXd knots;
  explicit Problem(int k) {
    const int n = static_cast<int>(times.size());
    knots = Eigen::MatrixXd::Zero((n + 1) * k, 2);
    const double wp[5][2] = {{0.0, 0.0}, {1.0, 2.0}, {3.0, -1.0}, {2.0, 4.0}, {-1.0, 1.0}};
    for (int i = 0; i <= n; ++i) knots.row(i * k) << wp[i][0], wp[i][1];
    knots(1, 0) = 0.5;  // a non-zero start velocity in x
  }
};

class MinimumDerivative : public ::testing::TestWithParam<int> {};

TEST_P(MinimumDerivative, PassesKnotsKeepsEndsAndIsSmoothUpTo2kMinus2) {
  const int k = GetParam();
  MinimumDerivativeSolver solver(k);
  Problem pb(k);
  const Eigen::MatrixXd d = solver.solve(pb.times, pb.knots);
  const int n = static_cast<int>(pb.times.size());
  std::vector<Eigen::MatrixXd> coeffs;
  for (int i = 0; i < n; ++i) coeffs.push_back(solver.coefficients(pb.times[i], d.block(i * k, 0, 2 * k, 2)));
  for (int col = 0; col < 2; ++col) {
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(derivative(coeffs[i], col, pb.times[i], 0, 0.0), pb.knots(i * k, col), 1e-9);
      EXPECT_NEAR(derivative(coeffs[i], col, pb.times[i], 0, 1.0), pb.knots((i + 1) * k, col), 1e-9);
    }
    for (int r = 1; r < k; ++r) {
      EXPECT_NEAR(derivative(coeffs[0], col, pb.times[0], r, 0.0), pb.knots(r, col), 1e-9);
      EXPECT_NEAR(derivative(coeffs[n - 1], col, pb.times[n - 1], r, 1.0), pb.knots(n * k + r, col), 1e-9);
    }
    // Optimality makes derivatives k..2k-2 continuous as well, beyond the shared 1..k-1.
    for (int i = 0; i + 1 < n; ++i) {
      for (int r = 1; r <= 2 * k - 2; ++r) {
        const double left = derivative(coeffs[i], col, pb.times[i], r, 1.0);
        const double right = derivative(coeffs[i + 1], col, pb.times[i + 1], r, 0.0);
        EXPECT_NEAR(left, right, 1e-6 * (1.0 + std::abs(left))) << "k " << k << " knot " << i + 1 << " r " << r;
      }
    }
  }
}

TEST_P(MinimumDerivative, PerturbedFreeDerivativesCostMore) {
  const int k = GetParam();
  MinimumDerivativeSolver solver(k);
  Problem pb(k);
  const Eigen::MatrixXd d = solver.solve(pb.times, pb.knots);
  const double best = solver.cost(pb.times, d);
  EXPECT_GT(best, 0.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  const int n = static_cast<int>(pb.times.size());
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXd p = d;
    for (int i = 0; i <= n; ++i)
      for (int r = 0; r < k; ++r)
        if (MinimumDerivativeSolver::isFree(i, r, n)) p.row(i * k + r) += Eigen::RowVector2d(noise(rng), noise(rng));
    EXPECT_GT(solver.cost(pb.times, p), best);
  }
}

TEST_P(MinimumDerivative, SolutionDoesNotDependOnTheTimeUnit) {
  // Scaling all times by s scales the r-th derivatives by s^-r (rest-to-rest) and the cost by s^(1-2k).
  const int k = GetParam();
  MinimumDerivativeSolver solver(k);
  Problem pb(k);
  pb.knots(1, 0) = 0.0;
  const Eigen::MatrixXd d = solver.solve(pb.times, pb.knots);
  std::vector<double> slow = pb.times;
  for (double& t : slow) t *= 50.0;
  const Eigen::MatrixXd ds = solver.solve(slow, pb.knots);
  for (int row = 0; row < d.rows(); ++row) {
    const double scale = std::pow(50.0, -(row % k));
    EXPECT_NEAR(ds(row, 0), d(row, 0) * scale, 1e-9 * (1.0 + std::abs(d(row, 0))));
  }
  EXPECT_NEAR(solver.cost(slow, ds) / solver.cost(pb.times, d), std::pow(50.0, 1 - 2 * k), 1e-9 * std::pow(50.0, 1 - 2 * k));
}

INSTANTIATE_TEST_SUITE_P(JerkAndSnap, MinimumDerivative, ::testing::Values(3, 4));

}  // namespace
}  // namespace agi
