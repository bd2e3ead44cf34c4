#include "fitting/least_squares.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/ceres.h>

namespace sievebench::fitting {

BoundedProblem::BoundedProblem(ceres::CostFunction* cost, std::vector<double> lower, std::vector<double> upper)
    : problem_(std::make_unique<ceres::Problem>()), x_(lower.size(), 0.0), lo_(std::move(lower)), hi_(std::move(upper)) {
  for (std::size_t i = 0; i < x_.size(); ++i) {
    x_[i] = std::isfinite(lo_[i]) && std::isfinite(hi_[i]) ? 0.5 * (lo_[i] + hi_[i]) : 0.0;
  }
  problem_->AddResidualBlock(cost, nullptr, x_.data());
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (std::isfinite(lo_[i])) problem_->SetParameterLowerBound(x_.data(), static_cast<int>(i), lo_[i]);
    if (std::isfinite(hi_[i])) problem_->SetParameterUpperBound(x_.data(), static_cast<int>(i), hi_[i]);
  }
}

BoundedProblem::~BoundedProblem() = default;

SolveOutcome BoundedProblem::solve(const std::vector<double>& start, const SolveSettings& s,
                                   const std::vector<bool>* fixed) {
  for (std::size_t i = 0; i < x_.size(); ++i) {
    double v = std::isfinite(start[i]) ? start[i] : 0.0;
    if (std::isfinite(lo_[i])) v = std::max(v, lo_[i]);
    if (std::isfinite(hi_[i])) v = std::min(v, hi_[i]);
    x_[i] = v;
  }
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.max_num_iterations = s.max_iterations;
  o.function_tolerance = s.function_tolerance;
  o.parameter_tolerance = s.parameter_tolerance;
  o.gradient_tolerance = s.gradient_tolerance;
  o.num_threads = 1;
  std::vector<int> constant;
  for (std::size_t i = 0; i < x_.size(); ++i)
    if ((fixed && i < fixed->size() && (*fixed)[i]) || (i < always_.size() && always_[i]))
      constant.push_back(static_cast<int>(i));
  if (!x_.empty() && constant.size() == x_.size()) {  // nothing free: evaluate at the start
    SolveOutcome out;
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    const std::vector<double> x0 = x_;
    const bool ok = evaluate(x0, r, J);
    out.x = x_;
    out.cost = ok ? 0.5 * r.squaredNorm() : std::numeric_limits<double>::quiet_NaN();
    out.finite = ok && std::isfinite(out.cost);
    out.converged = out.finite;
    out.failed = !ok;
    out.termination = ok ? "CONVERGENCE: every parameter held, evaluated only" : "FAILURE: evaluation failed";
    return out;
  }
  const bool subset = !constant.empty() && constant.size() < x_.size();
  if (subset) problem_->SetManifold(x_.data(), new ceres::SubsetManifold(static_cast<int>(x_.size()), constant));
  ceres::Solver::Summary sum;
  ceres::Solve(o, problem_.get(), &sum);
  if (subset) problem_->SetManifold(x_.data(), nullptr);  // Evaluate() must see the full Jacobian again
  SolveOutcome out;
  out.x = x_;
  out.cost = sum.final_cost;
  out.iterations = static_cast<int>(sum.iterations.size());
  out.finite = std::isfinite(out.cost) && std::all_of(x_.begin(), x_.end(), [](double v) { return std::isfinite(v); });
  out.converged = sum.termination_type == ceres::CONVERGENCE;
  out.failed = sum.termination_type == ceres::FAILURE || sum.termination_type == ceres::USER_FAILURE;
  out.termination = std::string(ceres::TerminationTypeToString(sum.termination_type)) + ": " + sum.message;
  return out;
}

bool BoundedProblem::evaluate(const std::vector<double>& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
  std::copy(x.begin(), x.end(), x_.begin());
  double cost = 0.0;
  std::vector<double> res;
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  eo.apply_loss_function = false;
  eo.num_threads = 1;
  if (!problem_->Evaluate(eo, &cost, &res, nullptr, &crs)) return false;
  r = Eigen::Map<Eigen::VectorXd>(res.data(), static_cast<Eigen::Index>(res.size()));
  J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[static_cast<std::size_t>(i)]; k < crs.rows[static_cast<std::size_t>(i) + 1]; ++k)
      J(i, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
  return r.allFinite() && J.allFinite();
}

CovarianceResult covariance_from_jacobian(const Eigen::MatrixXd& J, const Eigen::VectorXd& r,
                                          const std::vector<bool>& fixed, double scale) {
  const Eigen::Index p = J.cols(), n = J.rows();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CovarianceResult out;
  out.cov = Eigen::MatrixXd::Constant(p, p, nan);
  std::vector<Eigen::Index> free;
  for (Eigen::Index j = 0; j < p; ++j)
    if (!fixed[static_cast<std::size_t>(j)]) free.push_back(j);
  const Eigen::Index pf = static_cast<Eigen::Index>(free.size());
  if (pf == 0) return out;
  Eigen::MatrixXd Jf(n, pf);
  Eigen::VectorXd colscale(pf);
  for (Eigen::Index k = 0; k < pf; ++k) {
    Jf.col(k) = J.col(free[static_cast<std::size_t>(k)]);
    const double nrm = Jf.col(k).norm();
    colscale(k) = nrm > 0 ? nrm : 1.0;
    Jf.col(k) /= colscale(k);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jf, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const double smax = sv(0), smin = sv(pf - 1);
  out.cond_scaled = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
  out.rank_deficient = !(smin > 1e-14 * smax);
  const Eigen::MatrixXd& U = svd.matrixU();
  const Eigen::VectorXd qr = U.transpose() * r;
  const double perp = (r - U * qr).norm();
  const double dof = static_cast<double>(std::max<Eigen::Index>(n - pf, 1));
  out.relative_offset = perp > 0 ? (qr.norm() / std::sqrt(static_cast<double>(pf))) / (perp / std::sqrt(dof))
                                 : (qr.norm() > 0 ? std::numeric_limits<double>::infinity() : 0.0);
  if (out.rank_deficient) return out;
  const Eigen::MatrixXd V = svd.matrixV();
  Eigen::MatrixXd cs = V * sv.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose();
  for (Eigen::Index a = 0; a < pf; ++a)
    for (Eigen::Index b = 0; b < pf; ++b) {
      const double c = scale * cs(a, b) / (colscale(a) * colscale(b));
      out.cov(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]) = c;
      if (a != b) out.max_abs_corr = std::max(out.max_abs_corr, std::abs(cs(a, b)) / std::sqrt(cs(a, a) * cs(b, b)));
    }
  return out;
}

}  // namespace sievebench::fitting
