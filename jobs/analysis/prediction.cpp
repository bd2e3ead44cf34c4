#include "jobs/analysis/prediction.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <variant>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/result_store.h"
#include "db/sqlite.h"
#include "db/study_queries.h"
#include "db/sweep_store.h"
#include "fitting/benchmark_stats.h"
#include "fitting/fit_status.h"
#include "fitting/model_registry.h"
#include "fitting/surrogate/gaussian_process.h"
#include "fitting/surrogate/quadratic_surface.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/analysis/ranking.h"
#include "jobs/analysis/stored_fit.h"
#include "jobs/analysis/study.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;
using Surrogate = std::variant<fitting::GaussianProcess, fitting::QuadraticSurface>;

constexpr SurrogateKind kKinds[] = {SurrogateKind::gp_matern52, SurrogateKind::gp_squared_exponential,
                                    SurrogateKind::quadratic};
constexpr double kBandLow = 0.025, kBandHigh = 0.975;  // 95 % two-sided band

// Sample quantile by linear interpolation between order statistics (type 7); `v` sorted.
double quantile(const std::vector<double>& v, double p) {
  const double h = (static_cast<double>(v.size()) - 1.0) * p;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

Eigen::VectorXd unit_point(const std::vector<PredictionAxis>& axes, const std::vector<double>& x) {
  Eigen::VectorXd u(static_cast<Eigen::Index>(axes.size()));
  for (std::size_t a = 0; a < axes.size(); ++a) u[static_cast<Eigen::Index>(a)] = design_unit(axes[a].range, x[a]);
  return u;
}

fitting::SurrogatePoint predict_with(const Surrogate& s, const Eigen::VectorXd& u) {
  return std::visit([&](const auto& m) { return m.predict(u); }, s);
}
std::vector<fitting::LooPoint> loo_of(const Surrogate& s) {
  return std::visit([](const auto& m) { return m.leave_one_out(); }, s);
}
double extra_noise_of(const Surrogate& s) {
  struct Visitor {
    double operator()(const fitting::GaussianProcess& gp) const { return gp.hyper().extra_noise_var; }
    double operator()(const fitting::QuadraticSurface&) const { return 0.0; }
  };
  return std::visit(Visitor{}, s);
}

Surrogate fit_kind(SurrogateKind kind, const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& noise) {
  switch (kind) {
    case SurrogateKind::gp_matern52:
    case SurrogateKind::gp_squared_exponential: {
      fitting::GpOptions o;
      o.kernel = kind == SurrogateKind::gp_matern52 ? fitting::GpKernel::matern52 : fitting::GpKernel::squared_exponential;
      return fitting::GaussianProcess::fit(x, y, noise, o);
    }
    case SurrogateKind::quadratic:
      return fitting::QuadraticSurface::fit(x, y, noise);
  }
  throw std::logic_error("unknown surrogate kind");
}

// The data of one fitted scope (a class, the whole undersize, or the joint fit) at the design points.
struct ScopeData {
  int scope = -1;
  std::vector<std::size_t> points;           // design point index of each row
  Eigen::MatrixXd u;                         // unit-cube inputs, one row per point
  Eigen::MatrixXd mean_q;                    // seed mean of q, one row per point
  Eigen::MatrixXd noise;                     // noise variance of the mean, per point and component
  Eigen::MatrixXd within_cov;                // pooled within-point covariance of q (zero without replicates)
  std::vector<std::vector<std::vector<double>>> run_q;  // per point: q of each run
};

struct ScopeFit {
  ScopeData data;
  std::vector<Surrogate> components;
  Eigen::MatrixXd run_chol;  // chol(Σ_w + diag g²): run-to-run scatter at a new point
};

}  // namespace

std::string to_string(SurrogateKind kind) {
  switch (kind) {
    case SurrogateKind::gp_matern52: return "gaussian_process_matern52";
    case SurrogateKind::gp_squared_exponential: return "gaussian_process_squared_exponential";
    case SurrogateKind::quadratic: return "quadratic";
  }
  return "?";
}

std::vector<std::vector<double>> design_point_values(const PredictionData& data) {
  std::vector<std::vector<double>> out;
  for (const PredictionRun& r : data.runs) {
    if (std::find(out.begin(), out.end(), r.x) == out.end()) out.push_back(r.x);
  }
  return out;
}

bool in_convex_hull(const std::vector<std::vector<double>>& points, const std::vector<double>& p) {
  constexpr double tol = 1e-9;
  if (points.empty()) return false;
  const std::size_t d = p.size(), n = points.size();
  if (d == 1) {
    double lo = points[0][0], hi = points[0][0];
    for (const auto& q : points) lo = std::min(lo, q[0]), hi = std::max(hi, q[0]);
    return p[0] >= lo - tol && p[0] <= hi + tol;
  }
  // Phase I of the simplex method: rows A λ = b with A = [X^T; 1^T], b = [p; 1], λ >= 0; artificial
  // variables a >= 0 (rows flipped so that b >= 0), minimise Σ a. Feasible iff the minimum is ~0.
  // Bland's rule (smallest index enters and leaves) prevents cycling.
  const std::size_t m = d + 1, cols = n + m;
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m + 1), static_cast<Eigen::Index>(cols + 1));
  for (std::size_t r = 0; r < m; ++r) {
    const double b = r < d ? p[r] : 1.0;
    const double sign = b < 0.0 ? -1.0 : 1.0;
    for (std::size_t j = 0; j < n; ++j) t(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(j)) = sign * (r < d ? points[j][r] : 1.0);
    t(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(n + r)) = 1.0;
    t(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(cols)) = sign * b;
  }
  std::vector<std::size_t> basis(m);
  for (std::size_t r = 0; r < m; ++r) basis[r] = n + r;
  // Objective row: reduced costs of minimising Σ a (= − Σ of the constraint rows on the λ columns).
  const Eigen::Index obj = static_cast<Eigen::Index>(m);
  for (std::size_t r = 0; r < m; ++r) t.row(obj) -= t.row(static_cast<Eigen::Index>(r));
  for (std::size_t r = 0; r < m; ++r) t(obj, static_cast<Eigen::Index>(n + r)) = 0.0;
  for (int iter = 0; iter < 10000; ++iter) {
    std::optional<std::size_t> enter;
    for (std::size_t j = 0; j < cols; ++j) {
      if (t(obj, static_cast<Eigen::Index>(j)) < -1e-12) {
        enter = j;
        break;
      }
    }
    if (!enter) break;
    std::optional<std::size_t> leave;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < m; ++r) {
      const double a = t(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(*enter));
      if (a > 1e-12) {
        const double ratio = t(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(cols)) / a;
        if (ratio < best - 1e-15 || (std::fabs(ratio - best) <= 1e-15 && leave && basis[r] < basis[*leave])) {
          best = ratio;
          leave = r;
        }
      }
    }
    if (!leave) break;  // unbounded direction: cannot happen in phase I (objective bounded below by 0)
    const Eigen::Index lr = static_cast<Eigen::Index>(*leave);
    t.row(lr) /= t(lr, static_cast<Eigen::Index>(*enter));
    for (Eigen::Index r = 0; r <= obj; ++r) {
      if (r != lr) t.row(r) -= t(r, static_cast<Eigen::Index>(*enter)) * t.row(lr);
    }
    basis[*leave] = *enter;
  }
  return -t(obj, static_cast<Eigen::Index>(cols)) <= tol * static_cast<double>(m);
}

// ---- ResponseModel --------------------------------------------------------------------------------

struct ResponseModel::Impl {
  const fitting::ModelInfo* model = nullptr;
  PredictionData data;  // the runs used (excluded point removed)
  PredictOptions options;
  std::vector<std::vector<double>> points;  // design point values (raw)
  std::vector<std::vector<double>> unit_points;
  std::vector<DesignPoint> design;
  std::vector<ScopeFit> scopes;
  SurrogateScore chosen;
  std::vector<SurrogateScore> candidates;

  fitting::CurveInfo info_for(const ScopeInfo& s) const {
    fitting::CurveInfo ci;
    ci.diameter_m = s.diameter_m;
    if (data.deck) ci.aperture_m = data.deck->aperture_m, ci.wire_width_m = data.deck->wire_width_m;
    return ci;
  }

  // Curves (data.scopes index, R(t) on data.t_s) of the fitted scope `scope` at internal parameters q.
  std::vector<std::pair<std::size_t, std::vector<double>>> curves(int scope, const Eigen::VectorXd& q) const {
    const std::vector<double> qv(q.data(), q.data() + q.size());
    const std::vector<double> user = model->to_user(qv);
    std::vector<std::pair<std::size_t, std::vector<double>>> out;
    if (!model->joint) {
      for (std::size_t k = 0; k < data.scopes.size(); ++k) {
        if (data.scopes[k].scope == scope) out.emplace_back(k, evaluate_model(*model, user, data.t_s, info_for(data.scopes[k])));
      }
      return out;
    }
    std::vector<double> mix(data.t_s.size(), 0.0);
    double w0 = 0.0;
    std::optional<std::size_t> undersize;
    for (std::size_t k = 0; k < data.scopes.size(); ++k) {
      const ScopeInfo& s = data.scopes[k];
      if (s.scope == db::kScopeAllUndersize) {
        undersize = k;
        continue;
      }
      std::vector<double> r = evaluate_model(*model, user, data.t_s, info_for(s));
      for (std::size_t i = 0; i < r.size(); ++i) mix[i] += s.initial_mass_kg * r[i];
      w0 += s.initial_mass_kg;
      out.emplace_back(k, std::move(r));
    }
    if (undersize && w0 > 0.0) {
      for (double& v : mix) v /= w0;
      out.emplace_back(*undersize, std::move(mix));
    }
    return out;
  }

  std::string scope_label(int scope) const {
    for (const ScopeInfo& s : data.scopes) {
      if (s.scope == scope) return s.label;
    }
    return scope == db::kScopeAllUndersize ? "undersize" : "class " + std::to_string(scope);
  }

  // Squared curve errors of leave-one-point-out predictions of one kind, summed; count of terms.
  std::pair<double, std::size_t> loo_curve_error(const ScopeData& sd, const std::vector<Surrogate>& comps) const {
    std::vector<std::vector<fitting::LooPoint>> loo;
    for (const Surrogate& s : comps) loo.push_back(loo_of(s));
    double sum = 0.0;
    std::size_t count = 0;
    for (Eigen::Index i = 0; i < sd.mean_q.rows(); ++i) {
      Eigen::VectorXd q_loo(sd.mean_q.cols());
      for (Eigen::Index a = 0; a < sd.mean_q.cols(); ++a) q_loo[a] = loo[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)].mean;
      const auto pred = curves(sd.scope, q_loo);
      const auto ref = curves(sd.scope, sd.mean_q.row(i).transpose());
      for (std::size_t c = 0; c < pred.size(); ++c) {
        for (std::size_t t = 0; t < pred[c].second.size(); ++t) {
          const double e = pred[c].second[t] - ref[c].second[t];
          if (std::isfinite(e)) sum += e * e, ++count;
        }
      }
    }
    return {sum, count};
  }
};

ResponseModel::ResponseModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ResponseModel::~ResponseModel() = default;
ResponseModel::ResponseModel(ResponseModel&&) noexcept = default;
ResponseModel& ResponseModel::operator=(ResponseModel&&) noexcept = default;
const std::vector<DesignPoint>& ResponseModel::design_points() const { return impl_->design; }

ResponseModel ResponseModel::fit(const PredictionData& data, const PredictOptions& options,
                                 std::optional<std::size_t> exclude_point) {
  auto impl = std::make_unique<Impl>();
  impl->model = &fitting::find_model(data.model);
  impl->options = options;
  impl->data = data;
  const std::vector<std::vector<double>> all_points = design_point_values(data);
  impl->data.runs.clear();
  for (const PredictionRun& r : data.runs) {
    if (exclude_point && *exclude_point < all_points.size() && r.x == all_points[*exclude_point]) continue;
    impl->data.runs.push_back(r);
  }
  Impl& m = *impl;
  m.points = design_point_values(m.data);
  for (const auto& x : m.points) {
    const Eigen::VectorXd u = unit_point(m.data.axes, x);
    m.unit_points.emplace_back(u.data(), u.data() + u.size());
  }
  const std::size_t p = static_cast<std::size_t>(m.model->n_params);

  // Fitted scopes present in the runs, in data.scopes order (joint: the -1 fit only).
  std::vector<int> fitted_scopes;
  for (const ScopeInfo& s : m.data.scopes) {
    if (!m.model->joint || s.scope == db::kScopeAllUndersize) fitted_scopes.push_back(s.scope);
  }
  for (int scope : fitted_scopes) {
    ScopeData sd;
    sd.scope = scope;
    std::vector<std::vector<std::vector<double>>> per_point(m.points.size());
    for (const PredictionRun& r : m.data.runs) {
      const std::size_t i = static_cast<std::size_t>(std::find(m.points.begin(), m.points.end(), r.x) - m.points.begin());
      for (const auto& [s, user] : r.params) {
        if (s == scope) per_point[i].push_back(m.model->to_internal(user));
      }
    }
    for (std::size_t i = 0; i < per_point.size(); ++i) {
      if (!per_point[i].empty()) sd.points.push_back(i), sd.run_q.push_back(per_point[i]);
    }
    const Eigen::Index n = static_cast<Eigen::Index>(sd.points.size());
    if (n < kMinDesignPoints) continue;
    sd.u.resize(n, static_cast<Eigen::Index>(m.data.axes.size()));
    sd.mean_q.resize(n, static_cast<Eigen::Index>(p));
    sd.noise.resize(n, static_cast<Eigen::Index>(p));
    sd.within_cov = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
    Eigen::MatrixXd point_var(n, static_cast<Eigen::Index>(p));
    double dof = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& runs = sd.run_q[static_cast<std::size_t>(i)];
      const std::vector<double>& u = m.unit_points[sd.points[static_cast<std::size_t>(i)]];
      for (std::size_t a = 0; a < u.size(); ++a) sd.u(i, static_cast<Eigen::Index>(a)) = u[a];
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p));
      for (const auto& q : runs) mean += Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(p));
      mean /= static_cast<double>(runs.size());
      sd.mean_q.row(i) = mean.transpose();
      Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
      for (const auto& q : runs) {
        const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(p)) - mean;
        scatter += d * d.transpose();
      }
      sd.within_cov += scatter;
      dof += static_cast<double>(runs.size() - 1);
      point_var.row(i).setZero();
      if (runs.size() > 1) point_var.row(i) = (scatter.diagonal() / static_cast<double>(runs.size() - 1)).transpose();
    }
    if (dof > 0.0) sd.within_cov /= dof;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double ni = static_cast<double>(sd.run_q[static_cast<std::size_t>(i)].size());
      for (Eigen::Index a = 0; a < static_cast<Eigen::Index>(p); ++a) {
        const double pooled = sd.within_cov(a, a);
        const double shrunk = dof > 0.0 ? ((ni - 1.0) * point_var(i, a) + kNoisePriorDof * pooled) / (ni - 1.0 + kNoisePriorDof) : 0.0;
        sd.noise(i, a) = shrunk / ni;
      }
    }
    ScopeFit f;
    f.data = std::move(sd);
    m.scopes.push_back(std::move(f));
  }
  if (m.scopes.empty()) {
    throw std::invalid_argument("model " + data.model + ": fewer than " + std::to_string(kMinDesignPoints) +
                                " design points with a usable fit (" + std::to_string(m.points.size()) +
                                " points with runs); a surface needs more points");
  }

  // Candidates: every kind on every scope and component; the kind with the lowest curve CV error.
  std::vector<SurrogateKind> kinds;
  if (options.kind) {
    kinds.push_back(*options.kind);
  } else {
    kinds.assign(std::begin(kKinds), std::end(kKinds));
  }
  std::vector<std::vector<std::vector<Surrogate>>> fitted(kinds.size());  // [kind][scope][component]
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    double sum = 0.0;
    std::size_t count = 0;
    bool ok = true;
    for (const ScopeFit& sf : m.scopes) {
      std::vector<Surrogate> comps;
      try {
        for (Eigen::Index a = 0; a < static_cast<Eigen::Index>(p); ++a) {
          comps.push_back(fit_kind(kinds[k], sf.data.u, sf.data.mean_q.col(a), sf.data.noise.col(a)));
        }
      } catch (const std::invalid_argument&) {
        ok = false;  // e.g. too few points for a full quadratic
        break;
      }
      const auto [s, c] = m.loo_curve_error(sf.data, comps);
      sum += s, count += c;
      fitted[k].push_back(std::move(comps));
    }
    if (!ok) {
      if (options.kind) throw std::invalid_argument(to_string(kinds[k]) + ": not possible with " + std::to_string(m.points.size()) + " design points");
      fitted[k].clear();
      continue;
    }
    m.candidates.push_back({kinds[k], count ? std::sqrt(sum / static_cast<double>(count)) : fitting::kNaN});
  }
  std::size_t best = 0;
  for (std::size_t c = 1; c < m.candidates.size(); ++c) {
    if (m.candidates[c].cv_rmse < m.candidates[best].cv_rmse) best = c;
  }
  m.chosen = m.candidates[best];
  const std::size_t kind_index = static_cast<std::size_t>(std::find(kinds.begin(), kinds.end(), m.chosen.kind) - kinds.begin());
  for (std::size_t s = 0; s < m.scopes.size(); ++s) {
    ScopeFit& sf = m.scopes[s];
    sf.components = std::move(fitted[kind_index][s]);
    Eigen::MatrixXd cov = sf.data.within_cov;
    for (Eigen::Index a = 0; a < cov.rows(); ++a) cov(a, a) += extra_noise_of(sf.components[static_cast<std::size_t>(a)]);
    // Jitter keeps the factor defined when a component never varies between seeds.
    cov += 1e-12 * Eigen::MatrixXd::Identity(cov.rows(), cov.cols());
    Eigen::LLT<Eigen::MatrixXd> llt(cov);
    sf.run_chol = llt.info() == Eigen::Success ? Eigen::MatrixXd(llt.matrixL())
                                               : Eigen::MatrixXd(cov.diagonal().cwiseSqrt().asDiagonal());
  }

  // Design points for charts: seed mean and sd of the user parameters per fitted scope.
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    DesignPoint dp;
    dp.x = m.points[i];
    for (const PredictionRun& r : m.data.runs) dp.n_runs += r.x == dp.x;
    for (const ScopeFit& sf : m.scopes) {
      std::vector<std::vector<double>> users;
      for (const PredictionRun& r : m.data.runs) {
        if (r.x != dp.x) continue;
        for (const auto& [s, user] : r.params) {
          if (s == sf.data.scope) users.push_back(user);
        }
      }
      if (users.empty()) continue;
      std::vector<ParameterEstimate> est;
      for (std::size_t a = 0; a < p; ++a) {
        double mean = 0.0, ss = 0.0;
        for (const auto& u : users) mean += u[a] / static_cast<double>(users.size());
        for (const auto& u : users) ss += (u[a] - mean) * (u[a] - mean);
        est.push_back({m.model->param_names[a], mean,
                       users.size() > 1 ? std::sqrt(ss / static_cast<double>(users.size() - 1)) : fitting::kNaN});
      }
      dp.parameters.emplace_back(m.scope_label(sf.data.scope), std::move(est));
    }
    m.design.push_back(std::move(dp));
  }
  return ResponseModel(std::move(impl));
}

bool ResponseModel::inside_hull(const std::vector<double>& x) const {
  const Eigen::VectorXd u = unit_point(impl_->data.axes, x);
  return in_convex_hull(impl_->unit_points, std::vector<double>(u.data(), u.data() + u.size()));
}

std::vector<ParameterEstimate> ResponseModel::parameters(const std::string& scope_label, const std::vector<double>& x) const {
  const Impl& m = *impl_;
  const Eigen::VectorXd u = unit_point(m.data.axes, x);
  for (const ScopeFit& sf : m.scopes) {
    if (m.scope_label(sf.data.scope) != scope_label) continue;
    const std::size_t p = sf.components.size();
    std::vector<double> mu(p), sd(p);
    for (std::size_t a = 0; a < p; ++a) {
      const fitting::SurrogatePoint sp = predict_with(sf.components[a], u);
      mu[a] = sp.mean, sd[a] = std::sqrt(sp.latent_var);
    }
    const std::vector<double> centre = m.model->to_user(mu);
    std::mt19937_64 rng(m.options.seed);
    std::normal_distribution<double> normal;
    std::vector<double> sum(p, 0.0), sum2(p, 0.0);
    for (int k = 0; k < m.options.n_samples; ++k) {
      std::vector<double> q(p);
      for (std::size_t a = 0; a < p; ++a) q[a] = mu[a] + sd[a] * normal(rng);
      const std::vector<double> user = m.model->to_user(q);
      for (std::size_t a = 0; a < p; ++a) sum[a] += user[a], sum2[a] += user[a] * user[a];
    }
    std::vector<ParameterEstimate> out;
    const double ns = static_cast<double>(m.options.n_samples);
    for (std::size_t a = 0; a < p; ++a) {
      const double mean = sum[a] / ns;
      out.push_back({m.model->param_names[a], centre[a], std::sqrt(std::max(0.0, (sum2[a] - ns * mean * mean) / (ns - 1.0)))});
    }
    return out;
  }
  return {};
}

Prediction ResponseModel::predict(const std::vector<double>& x) const {
  const Impl& m = *impl_;
  if (x.size() != m.data.axes.size()) throw std::invalid_argument("predict: one value per swept axis needed");
  Prediction out;
  out.model = m.data.model;
  for (std::size_t a = 0; a < x.size(); ++a) out.at.emplace_back(m.data.axes[a].path, x[a]);
  out.extrapolation = !inside_hull(x);
  out.surrogate = m.chosen;
  out.candidates = m.candidates;
  const Eigen::VectorXd u = unit_point(m.data.axes, x);
  // Seeded sampler: the same request gives the same band.
  std::mt19937_64 rng(m.options.seed);
  std::normal_distribution<double> normal;
  for (const ScopeFit& sf : m.scopes) {
    const Eigen::Index p = static_cast<Eigen::Index>(sf.components.size());
    Eigen::VectorXd mu(p), sd(p);
    for (Eigen::Index a = 0; a < p; ++a) {
      const fitting::SurrogatePoint sp = predict_with(sf.components[static_cast<std::size_t>(a)], u);
      mu[a] = sp.mean, sd[a] = std::sqrt(sp.latent_var);
    }
    const auto centre = m.curves(sf.data.scope, mu);
    std::vector<std::vector<std::vector<double>>> samples(centre.size(),
                                                           std::vector<std::vector<double>>(m.data.t_s.size()));
    for (int k = 0; k < m.options.n_samples; ++k) {
      Eigen::VectorXd z1(p), z2(p);
      for (Eigen::Index a = 0; a < p; ++a) z1[a] = normal(rng), z2[a] = normal(rng);
      const Eigen::VectorXd q = mu + sd.cwiseProduct(z1) + sf.run_chol * z2;
      const auto c = m.curves(sf.data.scope, q);
      for (std::size_t j = 0; j < c.size(); ++j) {
        for (std::size_t t = 0; t < c[j].second.size(); ++t) {
          if (std::isfinite(c[j].second[t])) samples[j][t].push_back(c[j].second[t]);
        }
      }
    }
    for (std::size_t j = 0; j < centre.size(); ++j) {
      PredictedCurve pc;
      pc.scope = m.data.scopes[centre[j].first].scope;
      pc.label = m.data.scopes[centre[j].first].label;
      pc.t_s = m.data.t_s;
      pc.remaining_fraction = centre[j].second;
      for (auto& v : samples[j]) {
        std::sort(v.begin(), v.end());
        pc.lower.push_back(v.empty() ? fitting::kNaN : quantile(v, kBandLow));
        pc.upper.push_back(v.empty() ? fitting::kNaN : quantile(v, kBandHigh));
      }
      out.curves.push_back(std::move(pc));
    }
    out.parameters.emplace_back(m.scope_label(sf.data.scope), parameters(m.scope_label(sf.data.scope), x));
  }
  // Curves in data.scopes order (classes, then the undersize).
  std::stable_sort(out.curves.begin(), out.curves.end(), [](const PredictedCurve& a, const PredictedCurve& b) {
    return (a.scope < 0 ? 1 << 30 : a.scope) < (b.scope < 0 ? 1 << 30 : b.scope);
  });
  return out;
}

// ---- validation -----------------------------------------------------------------------------------

namespace {

// DEM curves of the runs at one point per scope on data.t_s (runs not covering a time: NaN there).
std::map<int, std::vector<std::vector<double>>> point_curves(const PredictionData& data, const std::vector<double>& x) {
  std::map<int, std::vector<std::vector<double>>> out;
  for (const PredictionRun& r : data.runs) {
    if (r.x != x) continue;
    for (const ScopeCurve& c : r.curves) {
      std::vector<double> v(data.t_s.size(), fitting::kNaN);
      for (std::size_t i = 0; i < data.t_s.size(); ++i) {
        if (!c.t_s.empty() && data.t_s[i] >= c.t_s.front() && data.t_s[i] <= c.t_s.back()) {
          v[i] = interpolate_linear(c.t_s, c.remaining_fraction, data.t_s[i]);
        }
      }
      out[c.scope].push_back(std::move(v));
    }
  }
  return out;
}

}  // namespace

Validation validate(const PredictionData& data, const PredictOptions& options) {
  Validation v;
  const std::vector<std::vector<double>> points = design_point_values(data);
  std::size_t inside_total = 0, samples_total = 0;
  std::vector<double> ratios;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ValidationPoint vp;
    for (std::size_t a = 0; a < data.axes.size(); ++a) vp.at.emplace_back(data.axes[a].path, points[i][a]);
    for (const PredictionRun& r : data.runs) vp.n_seeds += r.x == points[i];
    std::optional<ResponseModel> rm;
    try {
      rm = ResponseModel::fit(data, options, i);
    } catch (const std::invalid_argument& e) {
      v.notes.push_back("point " + std::to_string(i) + " not validated: " + e.what());
      continue;
    }
    const Prediction pred = rm->predict(points[i]);
    vp.extrapolation = pred.extrapolation;
    vp.kind = to_string(pred.surrogate.kind);
    const auto dem = point_curves(data, points[i]);
    double max_abs = 0.0, sum2 = 0.0, floor_r = fitting::kNaN;
    std::size_t n_delta = 0, inside = 0, n_samples = 0;
    for (const PredictedCurve& pc : pred.curves) {
      const auto it = dem.find(pc.scope);
      if (it == dem.end()) continue;
      const auto& runs = it->second;
      const double n = static_cast<double>(runs.size());
      for (std::size_t t = 0; t < pc.t_s.size(); ++t) {
        if (!(pc.t_s[t] > 0.0)) continue;  // R(0) = 1 for every model and run: not informative
        double mean = 0.0;
        std::size_t k = 0;
        for (const auto& r : runs) {
          if (std::isfinite(r[t])) mean += r[t], ++k;
        }
        if (k == 0 || !std::isfinite(pc.remaining_fraction[t])) continue;
        mean /= static_cast<double>(k);
        const double d = pc.remaining_fraction[t] - mean;
        max_abs = std::max(max_abs, std::fabs(d));
        sum2 += d * d, ++n_delta;
        for (const auto& r : runs) {
          if (!std::isfinite(r[t])) continue;
          ++n_samples;
          inside += r[t] >= pc.lower[t] && r[t] <= pc.upper[t];
        }
        if (runs.size() >= 2 && k == runs.size()) {
          // σ̂²(t) = mean_s d_s² (n − 1)/n, d_s = R_s − mean of the others (benchmark-statistics §2).
          double s2 = 0.0;
          for (const auto& r : runs) {
            const double others = (mean * n - r[t]) / (n - 1.0);
            s2 += (r[t] - others) * (r[t] - others);
          }
          const double sigma = std::sqrt(s2 / n * (n - 1.0) / n);
          floor_r = std::isfinite(floor_r) ? std::max(floor_r, sigma) : sigma;
        }
      }
    }
    if (n_delta == 0) {
      v.notes.push_back("point " + std::to_string(i) + ": no DEM curve to compare with");
      continue;
    }
    vp.max_abs_delta_r = max_abs;
    vp.rms_delta_r = std::sqrt(sum2 / static_cast<double>(n_delta));
    vp.inside_band_fraction = n_samples ? static_cast<double>(inside) / static_cast<double>(n_samples) : fitting::kNaN;
    vp.noise_floor = floor_r;
    inside_total += inside, samples_total += n_samples;
    if (std::isfinite(floor_r) && floor_r > 0.0) ratios.push_back(max_abs / floor_r);
    v.points.push_back(std::move(vp));
  }
  v.n_points = static_cast<int>(v.points.size());
  std::vector<double> maxes, rmses, floors;
  for (const ValidationPoint& p : v.points) {
    maxes.push_back(p.max_abs_delta_r), rmses.push_back(p.rms_delta_r), floors.push_back(p.noise_floor);
  }
  v.median_max_abs_delta_r = fitting::stats::median(maxes);
  v.max_max_abs_delta_r = maxes.empty() ? fitting::kNaN : *std::max_element(maxes.begin(), maxes.end());
  v.median_rms_delta_r = fitting::stats::median(rmses);
  v.median_noise_floor = fitting::stats::median(floors);
  v.median_ratio_to_noise_floor = fitting::stats::median(ratios);
  v.inside_band_fraction = samples_total ? static_cast<double>(inside_total) / static_cast<double>(samples_total) : fitting::kNaN;
  return v;
}

// ---- measured curve -------------------------------------------------------------------------------

std::vector<MeasuredComparison> compare_measured(const Prediction& prediction, const std::string& model,
                                                 const std::vector<double>& t_s,
                                                 const std::vector<std::vector<double>>& remaining_by_class,
                                                 const std::vector<std::string>& class_names) {
  const std::vector<fitting::FitResult> fits =
      fitting::fit_remaining_curves(t_s, remaining_by_class, class_names, {model});
  std::vector<MeasuredComparison> out;
  for (const fitting::FitResult& f : fits) {
    const std::string label = f.curve_label;
    const auto pc = std::find_if(prediction.curves.begin(), prediction.curves.end(),
                                 [&](const PredictedCurve& c) { return c.label == label; });
    if (pc == prediction.curves.end() || pc->t_s.empty()) continue;
    // The measured curve as the fit saw it: normalised to its first sample.
    std::vector<double> r;
    if (f.curve_index >= 0 && static_cast<std::size_t>(f.curve_index) < class_names.size()) {
      const auto& col = remaining_by_class[static_cast<std::size_t>(f.curve_index)];
      for (double w : col) r.push_back(col.front() > 0.0 ? w / col.front() : fitting::kNaN);
    } else {
      double w0 = 0.0;
      for (const auto& col : remaining_by_class) w0 += col.front();
      for (std::size_t i = 0; i < t_s.size(); ++i) {
        double w = 0.0;
        for (const auto& col : remaining_by_class) w += col[i];
        r.push_back(w0 > 0.0 ? w / w0 : fitting::kNaN);
      }
    }
    MeasuredComparison mc;
    mc.scope = label;
    mc.fit_status = std::string(fitting::to_string(f.status));
    for (std::size_t a = 0; a < f.param_names.size(); ++a) {
      mc.fitted.push_back({f.param_names[a], f.params[a], a < f.std_errors.size() ? f.std_errors[a] : fitting::kNaN});
    }
    double worst = 0.0;
    std::size_t inside = 0;
    for (std::size_t i = 0; i < t_s.size(); ++i) {
      if (!(t_s[i] > 0.0) || t_s[i] > pc->t_s.back() || !std::isfinite(r[i])) continue;
      const double pred = interpolate_linear(pc->t_s, pc->remaining_fraction, t_s[i]);
      const double lo = interpolate_linear(pc->t_s, pc->lower, t_s[i]);
      const double hi = interpolate_linear(pc->t_s, pc->upper, t_s[i]);
      worst = std::max(worst, std::fabs(pred - r[i]));
      inside += r[i] >= lo && r[i] <= hi;
      ++mc.n_samples;
    }
    if (mc.n_samples > 0) {
      mc.max_abs_delta_r = worst;
      mc.inside_band_fraction = static_cast<double>(inside) / static_cast<double>(mc.n_samples);
    }
    out.push_back(std::move(mc));
  }
  return out;
}

// ---- database -------------------------------------------------------------------------------------

namespace {

db::SweepRow open_sweep(db::Connection& c, const std::string& db_path, const std::string& sweep_name_or_id) {
  std::optional<db::SweepRow> sweep = db::find_sweep(c, sweep_name_or_id);
  if (!sweep && !sweep_name_or_id.empty() && sweep_name_or_id.find_first_not_of("0123456789") == std::string::npos) {
    sweep = db::get_sweep(c, db::SweepId{std::stoll(sweep_name_or_id)});
  }
  if (!sweep) throw std::runtime_error("no sweep '" + sweep_name_or_id + "' in " + db_path);
  return *sweep;
}

}  // namespace

PredictionData load_prediction_data(const std::string& db_path, const std::string& sweep_name_or_id,
                                    const std::string& model_name) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  const fitting::ModelInfo* model = nullptr;
  try {
    model = &fitting::find_model(model_name);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
  const db::SweepRow sweep = open_sweep(c, db_path, sweep_name_or_id);
  PredictionData data;
  data.sweep_name = sweep.name;
  data.model = model->name;
  const json spec = json::parse(sweep.spec_json, nullptr, false);
  std::vector<std::string> paths;
  if (spec.is_object() && spec.contains("axes") && spec["axes"].is_array()) {
    for (const json& a : spec["axes"]) {
      if (a.is_object() && a.contains("path") && a["path"].is_string()) paths.push_back(a["path"].get<std::string>());
    }
  }
  if (paths.empty()) throw std::runtime_error("sweep " + sweep.name + " has no swept axis: nothing to predict over");
  const std::vector<DesignRange> ranges = design_ranges_of(spec);

  std::map<std::int64_t, std::vector<db::FitRecord>> fits_by_run;
  db::FitFilter ff;
  ff.sweep = sweep.id;
  ff.model = model->name;
  for (db::FitRecord& f : db::list_fits(c, ff)) fits_by_run[f.run_id.value].push_back(std::move(f));

  std::map<int, ScopeInfo> scopes;
  std::map<int, std::pair<double, int>> w0;  // scope -> (sum of initial masses, runs)
  bool deck_set = false;
  for (const db::StudyJobRow& row : db::list_study_jobs(c, sweep.id)) {
    if (row.state != db::JobState::done || !row.run_id) continue;
    const json axes = json::parse(row.axes_json, nullptr, false);
    PredictionRun r;
    r.job_id = row.id.value;
    r.seed = static_cast<std::uint64_t>(row.seed);
    for (const std::string& p : paths) {
      if (!axes.is_object() || !axes.contains(p) || !axes[p].is_number()) {
        throw std::runtime_error("sweep " + sweep.name + ": axis " + p +
                                 " is not numeric in every job; predict needs numeric axes");
      }
      r.x.push_back(axes[p].get<double>());
    }
    const std::optional<db::JobDetail> job = db::job_detail(c, row.id);
    const std::optional<fitting::DeckGeometry> deck =
        job ? deck_geometry_from_scene(job->job.params_json) : std::nullopt;
    if (!deck_set) {
      data.deck = deck, deck_set = true;
    } else if (model->joint && deck && data.deck &&
               (deck->aperture_m != data.deck->aperture_m || !(deck->wire_width_m == data.deck->wire_width_m))) {
      throw std::runtime_error("model " + model->name + " depends on the deck geometry, which differs between the runs of sweep " +
                               sweep.name + ": not supported by predict");
    }
    const RunTarget rt = run_target(db::load_residual_curves(c, *row.run_id), deck);
    for (std::size_t i = 0; i < rt.target.curves.size(); ++i) {
      const fitting::Curve& cv = rt.target.curves[i];
      const int scope = rt.scopes[i];
      ScopeCurve sc;
      sc.scope = scope;
      sc.t_s = cv.t_s;
      for (double w : cv.remaining) sc.remaining_fraction.push_back(cv.initial > 0.0 ? w / cv.initial : fitting::kNaN);
      if (data.t_s.empty() && scope == db::kScopeAllUndersize) data.t_s = cv.t_s;
      r.curves.push_back(std::move(sc));
      ScopeInfo& info = scopes[scope];
      info.scope = scope;
      info.label = scope == db::kScopeAllUndersize ? "undersize" : cv.label;
      info.diameter_m = cv.diameter_m;
      w0[scope].first += cv.initial, w0[scope].second += 1;
    }
    for (const db::FitRecord& f : fits_by_run[row.run_id->value]) {
      if (!fitting::usable(fit_result_from_record(f).status)) continue;
      if (auto params = stored_params(*model, f.params_json)) r.params.emplace_back(f.scope, std::move(*params));
    }
    data.runs.push_back(std::move(r));
  }
  if (data.runs.empty()) throw std::runtime_error("sweep " + sweep.name + " has no done run");
  if (data.t_s.empty()) data.t_s = data.runs.front().curves.empty() ? std::vector<double>{} : data.runs.front().curves.front().t_s;
  for (auto& [scope, info] : scopes) {
    info.initial_mass_kg = w0[scope].second ? w0[scope].first / w0[scope].second : 0.0;
    if (scope >= 0) data.scopes.push_back(info);
  }
  if (scopes.count(db::kScopeAllUndersize)) data.scopes.push_back(scopes[db::kScopeAllUndersize]);

  for (std::size_t a = 0; a < paths.size(); ++a) {
    PredictionAxis axis;
    axis.path = paths[a];
    if (a < ranges.size()) {
      axis.range = ranges[a];
    } else {
      double lo = data.runs.front().x[a], hi = lo;
      for (const PredictionRun& r : data.runs) lo = std::min(lo, r.x[a]), hi = std::max(hi, r.x[a]);
      if (!(hi > lo)) throw std::runtime_error("sweep " + sweep.name + ": axis " + paths[a] + " has a single value among the done runs");
      axis.range = {lo, hi, false, false};
    }
    data.axes.push_back(axis);
  }
  return data;
}

std::string default_prediction_model(const std::string& db_path, const std::string& sweep_name_or_id) {
  // The best group of the replicate-aware benchmark (its best mean rank first); a sweep without
  // replicated points has no groups, and the in-sample AICc ranking decides.
  BenchmarkOptions options;
  options.breakdown = false;
  const std::vector<std::string> group = best_group(benchmark_database(db_path, sweep_name_or_id, options).overall);
  if (!group.empty()) return group.front();
  const Ranking r = rank_database(db_path, sweep_name_or_id, {});
  const std::string best = best_model(r.models);
  if (best.empty()) throw std::runtime_error("no ranked model in sweep " + sweep_name_or_id + " (run `sievebench fit` first)");
  return best;
}

std::size_t axis_index(const std::vector<PredictionAxis>& axes, const std::string& name) {
  std::vector<std::size_t> match;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const std::string& p = axes[a].path;
    if (p == name || p.substr(p.rfind('/') + 1) == name) match.push_back(a);
  }
  if (match.size() != 1) {
    std::string names;
    for (const auto& a : axes) names += (names.empty() ? "" : ", ") + a.path;
    throw std::invalid_argument("axis '" + name + "': " + (match.empty() ? "no" : "more than one") +
                                " swept axis of that name (axes: " + names + ")");
  }
  return match.front();
}

std::vector<double> parse_at(const std::vector<PredictionAxis>& axes, const std::vector<std::string>& at) {
  std::vector<std::optional<double>> values(axes.size());
  for (const std::string& item : at) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--at '" + item + "': expected AXIS=VALUE");
    const std::string name = item.substr(0, eq), text = item.substr(eq + 1);
    std::size_t axis = 0;
    try {
      axis = axis_index(axes, name);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--at '" + item + "': " + e.what());
    }
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || text.empty() || !std::isfinite(v)) {
      throw std::invalid_argument("--at '" + item + "': '" + text + "' is not a finite number");
    }
    if (axes[axis].range.log && !(v > 0.0)) {
      throw std::invalid_argument("--at '" + item + "': axis " + axes[axis].path + " is a log axis, the value must be > 0");
    }
    if (values[axis]) throw std::invalid_argument("--at: axis " + axes[axis].path + " given twice");
    values[axis] = v;
  }
  std::vector<double> out;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (!values[a]) throw std::invalid_argument("--at: no value for swept axis " + axes[a].path);
    out.push_back(*values[a]);
  }
  return out;
}

}  // namespace sievebench::jobs
