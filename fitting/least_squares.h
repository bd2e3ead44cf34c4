#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace ceres {
class CostFunction;
class Problem;
}  // namespace ceres

namespace sievebench::fitting {

// Ceres settings shared by every fit (docs/fitting.md §1.3): DENSE_QR, SILENT, one thread.
struct SolveSettings {
  int max_iterations = 300;
  // ftol 1e-10: relative cost excess <= 1e-10 keeps the Bates-Watts relative offset ~1e-4 at N = 300,
  // and stops the crawl along flat directions towards a bound (docs/fitting.md §2: estimates at ftol 1e-6
  // are already within 0.02 SE of ftol 1e-12). Exact (zero-residual) fits converge quadratically anyway.
  double function_tolerance = 1e-10;
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-14;
};

struct SolveOutcome {
  std::vector<double> x;
  double cost = 0.0;          // Ceres cost = SSE/2 of the (weighted) residuals
  int iterations = 0;
  bool finite = false;        // cost and x finite
  bool converged = false;     // Ceres CONVERGENCE (necessary, never sufficient)
  bool failed = false;        // Ceres FAILURE / USER_FAILURE
  std::string termination;    // "CONVERGENCE: <message>" etc.
};

// One residual block with bounds, reused for every start (Problem construction is a third of a fit).
// Infinite bounds mean "unbounded". Takes ownership of `cost`.
class BoundedProblem {
 public:
  BoundedProblem(ceres::CostFunction* cost, std::vector<double> lower, std::vector<double> upper);
  ~BoundedProblem();
  BoundedProblem(const BoundedProblem&) = delete;
  BoundedProblem& operator=(const BoundedProblem&) = delete;

  // Starts are clamped into the box first (Ceres would project them silently: pitfall 6). With
  // `fixed`, those parameters are held constant (SubsetManifold) for this solve only: used to polish
  // the free parameters once others sit on a bound. Parameters set by hold() are held in every solve
  // at their start value; when nothing is free the solve only evaluates (CONVERGENCE, 0 iterations).
  SolveOutcome solve(const std::vector<double>& start, const SolveSettings& s,
                     const std::vector<bool>* fixed = nullptr);
  // Parameters held in every later solve (user-fixed parameters); empty = none.
  void hold(std::vector<bool> always) { always_ = std::move(always); }
  const std::vector<bool>& held() const { return always_; }
  // Residuals r and Jacobian J at x; false when evaluation fails or anything is non-finite (the
  // guard that keeps non-finite Jacobians away from any SVD: pitfall 3).
  bool evaluate(const std::vector<double>& x, Eigen::VectorXd& r, Eigen::MatrixXd& J);
  int n_params() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& lower() const { return lo_; }
  const std::vector<double>& upper() const { return hi_; }

 private:
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<double> x_, lo_, hi_;
  std::vector<bool> always_;
};

// Covariance of the free parameters from J (own SVD, column-scaled), conditional on the fixed ones.
struct CovarianceResult {
  Eigen::MatrixXd cov;             // p x p, rows/columns of fixed parameters are NaN
  double cond_scaled = 0.0;        // column-scaled condition number of J_free
  double max_abs_corr = 0.0;       // largest |off-diagonal correlation| among free parameters
  double relative_offset = 0.0;    // Bates & Watts (1981) relative offset criterion (see below)
  bool rank_deficient = false;     // a singular value <= 1e-14 x the largest
};
// cov = scale * (J_f^T J_f)^-1 over free columns. relative_offset = (|Q^T r|/sqrt(p_f)) /
// (|r - Q Q^T r|/sqrt(N - p_f)), Q an orthonormal basis of range(J_f): near zero at a true
// least-squares optimum whatever Ceres reports (Bates & Watts, Technometrics 23 (1981) 179-183,
// tolerance 1e-3).
CovarianceResult covariance_from_jacobian(const Eigen::MatrixXd& J, const Eigen::VectorXd& r,
                                          const std::vector<bool>& fixed, double scale);

}  // namespace sievebench::fitting
