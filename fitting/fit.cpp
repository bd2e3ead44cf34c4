#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <Eigen/Dense>

#include "fitting/engine.h"
#include "fitting/least_squares.h"

namespace sievebench::fitting {

namespace {

constexpr double kBoundTol = 1e-6;        // fraction of the bound span counted as "at the bound"
constexpr double kStartMargin = 1e-4;     // starts are moved this fraction of the span inside the box
constexpr double kAgreeRel = 1e-6;        // starts "agree" when their costs differ by less than this
                                          // (Delta AIC = N Delta cost/cost ~ 3e-4 at N = 300: same optimum)
constexpr double kOffsetTol = 1e-3;       // Bates & Watts relative offset tolerance
constexpr double kCondAmbiguous = 1e8;    // column-scaled cond(J) at which SEs are meaningless [J]
constexpr double kCorrAmbiguous = 0.9999; // Prism's "ambiguous" dependency
constexpr double kPoissonMuFloor = 0.5;   // IRLS weight floor: expected counts below are weighted as 0.5 [J]

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) { h ^= c; h *= 1099511628211ull; }
  return h;
}

struct Core {
  FitStatus status = FitStatus::ok;
  std::string message;
  std::vector<double> q;
  std::vector<bool> fixed;
  CovarianceResult cov;
  bool have_cov = false;
  int iterations = 0, n_starts = 0, n_best = 0;
  std::string termination;
  double deviance = kNaN;
};

void set_poisson_weights(const ModelOps& ops, ResidualData& d, const std::vector<double>& q) {
  std::size_t j = 0;
  for (std::size_t c = 0; c < d.curves.size(); ++c) {
    const PreparedCurve& pc = d.curves[c];
    double prev = ops.predict(q.data(), pc.t_s[0], d.info[c]);
    for (std::size_t i = 1; i < pc.t_s.size(); ++i, ++j) {
      const double s = ops.predict(q.data(), pc.t_s[i], d.info[c]);
      d.weights[j] = 1.0 / std::sqrt(std::max(pc.n0 * (prev - s), kPoissonMuFloor));
      prev = s;
    }
    d.weights[j++] = 1.0 / std::sqrt(std::max(pc.n0 * prev, kPoissonMuFloor));
  }
}

// Least-squares weights 1/sigma_R per residual (1 for curves without sigma).
void set_sigma_weights(ResidualData& d) {
  d.weights.assign(d.n_residuals, 1.0);
  std::size_t j = 0;
  for (const PreparedCurve& pc : d.curves) {
    for (std::size_t i = 0; i < pc.t_s.size(); ++i, ++j)
      if (!pc.sigma_r.empty()) d.weights[j] = 1.0 / pc.sigma_r[i];
  }
}

double poisson_deviance(const ModelOps& ops, const ResidualData& d, const std::vector<double>& q) {
  double dev = 0.0;
  auto term = [](double c, double mu) {
    mu = std::max(mu, 1e-300);
    return (c > 0 ? c * std::log(c / mu) : 0.0) - (c - mu);
  };
  for (std::size_t c = 0; c < d.curves.size(); ++c) {
    const PreparedCurve& pc = d.curves[c];
    double prev = ops.predict(q.data(), pc.t_s[0], d.info[c]);
    for (std::size_t i = 1; i < pc.t_s.size(); ++i) {
      const double s = ops.predict(q.data(), pc.t_s[i], d.info[c]);
      dev += term(pc.count[i - 1] - pc.count[i], pc.n0 * (prev - s));
      prev = s;
    }
    dev += term(pc.count.back(), pc.n0 * prev);
  }
  return 2.0 * dev;
}

// Parameters at a bound; parameters in `held` (user-fixed) never count as at a bound.
std::vector<bool> at_bounds(const ModelOps& ops, const std::vector<double>& q, const std::vector<bool>& held) {
  std::vector<bool> f(q.size(), false);
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (i < held.size() && held[i]) continue;
    const double span = ops.upper[i] - ops.lower[i];
    f[i] = q[i] - ops.lower[i] <= kBoundTol * span || ops.upper[i] - q[i] <= kBoundTol * span;
  }
  return f;
}

// True when every parameter is in `a` or in `b`.
bool all_held(const std::vector<bool>& a, const std::vector<bool>& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!a[i] && !(i < b.size() && b[i])) return false;
  return true;
}

bool kkt_at_bounds(const ModelOps& ops, BoundedProblem& prob, const std::vector<double>& x,
                   const std::vector<bool>& held) {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!prob.evaluate(x, r, J)) return false;
  const Eigen::VectorXd g = J.transpose() * r;  // d cost / dq
  for (std::size_t i = 0; i < held.size(); ++i) {
    if (!held[i]) continue;
    const bool at_lower = x[i] - ops.lower[i] <= ops.upper[i] - x[i];
    if (at_lower ? g(static_cast<Eigen::Index>(i)) < 0 : g(static_cast<Eigen::Index>(i)) > 0) return false;
  }
  return true;
}

// One start. Ceres' projected steps converge slowly once a bound is active (~80 iterations instead of
// 3-5, docs/fitting.md §3 pitfall 7), and a parameter whose optimum is "at infinity" (a limit model, e.g.
// ferrara_preti a -> 0 is first order) crawls along a flat valley for hundreds of iterations. So each
// start first gets kShortIterations. If it has not converged, every parameter is probed at the bound
// it is moving towards: that parameter (and any already on a bound) is held there (SubsetManifold:
// unconstrained and fast) while the others are polished. The best probe is accepted if its cost is
// no higher than the unfinished run's and it satisfies the KKT sign condition (the cost gradient
// points out of the box for every held parameter); otherwise the run simply continues from where it
// stopped.
constexpr int kShortIterations = 15;  // well-posed starts converge in 3-12 iterations
SolveOutcome solve_start(const ModelOps& ops, BoundedProblem& prob, const std::vector<double>& start,
                         const SolveSettings& ss) {
  SolveSettings shortrun = ss;
  shortrun.max_iterations = std::min(ss.max_iterations, kShortIterations);
  SolveOutcome so = prob.solve(start, shortrun);
  if (so.converged || !so.finite || so.failed) return so;
  int used = so.iterations;
  const std::vector<bool> held0 = at_bounds(ops, so.x, prob.held());
  SolveOutcome best_probe;
  bool have_probe = false;
  std::vector<bool> best_held;
  auto probe = [&](const std::vector<double>& y, const std::vector<bool>& held) {
    if (all_held(held, prob.held())) return;  // nothing left free
    SolveOutcome p = prob.solve(y, ss, &held);
    used += p.iterations;
    if (!p.finite || p.failed || !p.converged) return;
    if (!have_probe || p.cost < best_probe.cost) {
      best_probe = p;
      best_held = held;
      have_probe = true;
    }
  };
  if (std::find(held0.begin(), held0.end(), true) != held0.end()) probe(so.x, held0);
  for (std::size_t i = 0; i < so.x.size(); ++i) {
    if (held0[i] || (i < prob.held().size() && prob.held()[i])) continue;
    const double moved = so.x[i] - std::clamp(start[i], ops.lower[i], ops.upper[i]);
    if (moved == 0.0) continue;
    std::vector<double> y = so.x;
    std::vector<bool> held = held0;
    y[i] = moved < 0 ? ops.lower[i] : ops.upper[i];
    held[i] = true;
    probe(y, held);
  }
  if (have_probe && best_probe.cost <= so.cost && kkt_at_bounds(ops, prob, best_probe.x, best_held)) {
    best_probe.iterations = used;
    return best_probe;
  }
  SolveOutcome next = prob.solve(so.x, ss);
  next.iterations += used;
  if (!next.finite || next.failed) return so;
  return next;
}

// Multi-start least squares (+ IRLS for Poisson) and the checks that do not need the metrics.
Core solve_core(const ModelOps& ops, ResidualData& d, const FitOptions& opt, const std::vector<double>* hint,
                const HeldParams& hp) {
  Core out;
  const std::size_t P = static_cast<std::size_t>(ops.n_params);
  const bool poisson = d.poisson;
  d.poisson = false;
  set_sigma_weights(d);
  BoundedProblem prob(ops.make_cost(&d), ops.lower, ops.upper);
  prob.hold(hp.held);
  SolveSettings ss;
  ss.max_iterations = opt.max_iterations;

  auto inside = [&](std::vector<double> q) {
    for (std::size_t i = 0; i < P; ++i) {
      if (hp.held[i]) {
        q[i] = hp.q[i];
        continue;
      }
      const double span = ops.upper[i] - ops.lower[i];
      if (!std::isfinite(q[i])) q[i] = 0.5 * (ops.lower[i] + ops.upper[i]);
      q[i] = std::clamp(q[i], ops.lower[i] + kStartMargin * span, ops.upper[i] - kStartMargin * span);
    }
    return q;
  };
  std::vector<double> s0(P, kNaN);
  StartData sd{&d.curves, d.info};
  ops.initial_guess(sd, s0.data());
  s0 = inside(s0);
  std::mt19937_64 rng(opt.seed ^ fnv1a(ops.name));
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);

  std::vector<std::vector<double>> starts;
  if (hint) starts.push_back(inside(*hint));
  starts.push_back(s0);
  const int n_starts = std::max(1, opt.n_starts);
  SolveOutcome best;
  bool have_best = false;
  std::vector<double> costs;
  std::string first_failure;
  for (int k = 0; k < n_starts; ++k) {
    std::vector<double> start;
    if (static_cast<std::size_t>(k) < starts.size()) {
      start = starts[static_cast<std::size_t>(k)];
    } else {
      start = s0;
      for (double& v : start) v += jitter(rng);
      start = inside(start);
    }
    SolveOutcome so = solve_start(ops, prob, start, ss);
    out.iterations += so.iterations;
    ++out.n_starts;
    if (!so.finite || so.failed) {
      if (first_failure.empty()) first_failure = so.termination;
      continue;
    }
    costs.push_back(so.cost);
    if (!have_best || so.cost < best.cost) { best = so; have_best = true; }
    const double lim = best.cost * (1.0 + kAgreeRel) + 1e-300;
    const int agree = static_cast<int>(std::count_if(costs.begin(), costs.end(), [&](double c) { return c <= lim; }));
    if (agree >= opt.n_agree_stop) break;
  }
  if (!have_best) {
    out.status = FitStatus::eval_failed;
    out.message = "every start failed: " + first_failure;
    out.termination = first_failure;
    return out;
  }
  {
    const double lim = best.cost * (1.0 + kAgreeRel) + 1e-300;
    out.n_best = static_cast<int>(std::count_if(costs.begin(), costs.end(), [&](double c) { return c <= lim; }));
  }
  if (!best.converged) {
    SolveSettings retry = ss;
    retry.max_iterations = 3 * ss.max_iterations;
    SolveOutcome so = solve_start(ops, prob, best.x, retry);
    out.iterations += so.iterations;
    if (so.finite && !so.failed && so.cost <= best.cost) best = so;
    if (!best.converged) {
      out.status = FitStatus::not_converged;
      out.message = "no convergence after a retry with 3x the iteration limit";
    }
  }
  out.q = best.x;
  out.termination = best.termination;

  if (poisson) {
    d.poisson = true;
    for (int pass = 0; pass < std::max(1, opt.irls_passes); ++pass) {
      set_poisson_weights(ops, d, out.q);
      SolveOutcome so = solve_start(ops, prob, out.q, ss);
      out.iterations += so.iterations;
      if (!so.finite || so.failed) {
        out.status = FitStatus::eval_failed;
        out.message = "Poisson IRLS solve failed: " + so.termination;
        out.termination = so.termination;
        return out;
      }
      double change = 0.0;
      for (std::size_t i = 0; i < P; ++i) change = std::max(change, std::abs(so.x[i] - out.q[i]));
      out.q = so.x;
      out.termination = so.termination;
      if (!so.converged && out.status == FitStatus::ok) {
        out.status = FitStatus::not_converged;
        out.message = "Poisson IRLS solve did not converge";
      }
      if (change < 1e-9) break;
    }
    out.deviance = poisson_deviance(ops, d, out.q);
  }

  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  const double n = static_cast<double>(d.n_residuals);
  const bool weighted = std::any_of(d.curves.begin(), d.curves.end(), [](const PreparedCurve& c) { return !c.sigma_r.empty(); });
  const double p_free = static_cast<double>(P) - hp.n_user;
  auto assess = [&]() {
    if (!prob.evaluate(out.q, r, J)) return false;
    out.fixed = at_bounds(ops, out.q, hp.held);
    std::vector<bool> not_free = out.fixed;
    for (std::size_t i = 0; i < P; ++i) not_free[i] = not_free[i] || hp.held[i];
    const bool absolute = d.poisson || (weighted && opt.absolute_sigma);
    const double scale = absolute ? 1.0 : r.squaredNorm() / std::max(1.0, n - p_free);
    out.cov = covariance_from_jacobian(J, r, not_free, scale);
    out.have_cov = true;
    return true;
  };
  if (!assess()) {
    out.status = FitStatus::eval_failed;
    out.message = "non-finite residuals or Jacobian at the optimum";
    return out;
  }
  auto offset_fails = [&]() {
    const bool exact = r.norm() <= 1e-10 * std::sqrt(n);
    return !exact && !out.cov.rank_deficient && out.cov.relative_offset > kOffsetTol;
  };
  const bool any_fixed = std::find(out.fixed.begin(), out.fixed.end(), true) != out.fixed.end();
  if (out.status == FitStatus::ok && any_fixed && offset_fails()) {
    // Projected steps crawl along an active bound: polish the free parameters with the bound ones held.
    const std::vector<bool> held = out.fixed;
    const std::vector<double> before = out.q;
    SolveOutcome so = prob.solve(out.q, ss, &held);
    out.iterations += so.iterations;
    if (so.finite && !so.failed) out.q = so.x;
    if (!assess()) {
      out.q = before;
      assess();
    }
  }
  if (out.status == FitStatus::ok && offset_fails()) {
    std::ostringstream m;
    m << "relative offset " << out.cov.relative_offset << " > " << kOffsetTol
      << ": not at a least-squares optimum although Ceres reported " << best.termination;
    out.status = FitStatus::not_converged;
    out.message = m.str();
  }
  return out;
}

double model_passage_time(const ModelOps& ops, const std::vector<double>& q, const CurveInfo& ci, double t_end,
                          double x) {
  const double level = 1.0 - x;
  double hi = std::max(t_end, 1e-9);
  while (ops.predict(q.data(), hi, ci) > level) {
    hi *= 2.0;
    if (hi > 1e4 * std::max(t_end, 1e-9)) return kNaN;
  }
  double lo = 0.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ops.predict(q.data(), mid, ci) > level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Signed relative t_x error; joint fits: the per-curve value of largest magnitude.
double passage_error(const ModelOps& ops, const std::vector<double>& q, const std::vector<PreparedCurve>& obs,
                     const std::vector<CurveInfo>& info, double x) {
  double worst = kNaN;
  for (std::size_t c = 0; c < obs.size(); ++c) {
    const double to = observed_passage_time(obs[c].t_s, obs[c].r, x);
    const double tm = model_passage_time(ops, q, info[c], obs[c].t_s.back(), x);
    const double e = (tm - to) / to;
    if (std::isfinite(e) && !(std::abs(e) <= std::abs(worst))) worst = e;
  }
  return worst;
}

ResidualData make_data(std::vector<PreparedCurve> curves, std::vector<CurveInfo> info, bool poisson) {
  ResidualData d;
  d.curves = std::move(curves);
  d.info = std::move(info);
  d.poisson = poisson;
  for (const auto& c : d.curves) d.n_residuals += c.t_s.size();
  d.weights.assign(d.n_residuals, 1.0);
  return d;
}

std::string format_value(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

}  // namespace

std::string hold_params(const ModelOps& ops, const std::vector<FixedParam>& fixed, HeldParams& out,
                        std::size_t* bad_index) {
  const std::size_t P = static_cast<std::size_t>(ops.n_params);
  out = HeldParams{};
  out.held.assign(P, false);
  out.q.assign(P, kNaN);
  std::vector<double> u = ops.example;
  std::vector<std::size_t> entry_of(P, fixed.size());  // user parameter -> entry of `fixed`
  auto fail = [&](std::size_t k, const std::string& why) {
    if (bad_index) *bad_index = k;
    out = HeldParams{};
    out.held.assign(P, false);
    out.q.assign(P, kNaN);
    return why;
  };
  std::string names;
  for (const std::string& n : ops.param_names) names += (names.empty() ? "" : ", ") + n;
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    const FixedParam& f = fixed[k];
    if (f.model != ops.name) continue;
    const auto it = std::find(ops.param_names.begin(), ops.param_names.end(), f.param);
    if (it == ops.param_names.end())
      return fail(k, "model " + ops.name + " has no parameter '" + f.param + "' (its parameters: " + names + ")");
    const std::size_t i = static_cast<std::size_t>(it - ops.param_names.begin());
    if (entry_of[i] != fixed.size()) return fail(k, ops.name + "." + f.param + " is fixed twice");
    if (!std::isfinite(f.value)) return fail(k, "the value of " + ops.name + "." + f.param + " is not a finite number");
    entry_of[i] = k;
    u[i] = f.value;
    out.user_mask |= 1u << i;
    ++out.n_user;
  }
  if (out.n_user == 0) return "";
  // Structure of du/dq at the example parameters.
  std::vector<double> q0(P), u0(P), G(P * P);
  ops.to_internal(ops.example.data(), q0.data());
  ops.to_user(q0.data(), u0.data(), G.data());
  std::vector<bool> cols(P, false);
  std::size_t first = fixed.size();
  for (std::size_t i = 0; i < P; ++i) {
    if (entry_of[i] == fixed.size()) continue;
    first = std::min(first, entry_of[i]);
    for (std::size_t j = 0; j < P; ++j) cols[j] = cols[j] || G[i * P + j] != 0.0;
  }
  const int n_cols = static_cast<int>(std::count(cols.begin(), cols.end(), true));
  if (n_cols != out.n_user) {
    std::string partners;
    for (std::size_t i = 0; i < P; ++i) {
      if (entry_of[i] != fixed.size()) continue;
      bool shares = false;
      for (std::size_t j = 0; j < P; ++j) shares = shares || (cols[j] && G[i * P + j] != 0.0);
      if (shares) partners += (partners.empty() ? "" : ", ") + ops.param_names[i];
    }
    return fail(first, "the parameterisation of " + ops.name + " couples the fixed parameter(s) with " + partners +
                           ": fix them together");
  }
  std::vector<double> q(P);
  ops.to_internal(u.data(), q.data());
  for (std::size_t j = 0; j < P; ++j) {
    if (!cols[j]) continue;
    if (!(std::isfinite(q[j]) && q[j] >= ops.lower[j] && q[j] <= ops.upper[j])) {
      // Report the user range of a parameter that depends on this coordinate alone.
      std::string range;
      for (std::size_t i = 0; i < P; ++i) {
        if (entry_of[i] == fixed.size() || G[i * P + j] == 0.0) continue;
        bool alone = true;
        for (std::size_t m = 0; m < P; ++m) alone = alone && (m == j || G[i * P + m] == 0.0);
        if (!alone) continue;
        std::vector<double> qa = q0, qb = q0, ua(P), ub(P), g(P * P);
        qa[j] = ops.lower[j];
        qb[j] = ops.upper[j];
        ops.to_user(qa.data(), ua.data(), g.data());
        ops.to_user(qb.data(), ub.data(), g.data());
        range = " [" + format_value(std::min(ua[i], ub[i])) + ", " + format_value(std::max(ua[i], ub[i])) + "]";
        return fail(entry_of[i], "value " + format_value(u[i]) + " of " + ops.name + "." + ops.param_names[i] +
                                     " is outside the model's range" + range);
      }
      return fail(first, "the fixed values of " + ops.name + " lie outside the model's range");
    }
  }
  std::vector<double> qh = q0, uh(P), g(P * P);
  for (std::size_t j = 0; j < P; ++j)
    if (cols[j]) qh[j] = q[j];
  ops.to_user(qh.data(), uh.data(), g.data());
  for (std::size_t i = 0; i < P; ++i) {
    if (entry_of[i] == fixed.size()) continue;
    if (!(std::abs(uh[i] - u[i]) <= 1e-9 * std::max(1.0, std::abs(u[i]))))
      return fail(entry_of[i], "value " + format_value(u[i]) + " of " + ops.name + "." + ops.param_names[i] +
                                   " cannot be represented by the model's parameterisation");
  }
  for (std::size_t j = 0; j < P; ++j) {
    out.held[j] = cols[j];
    if (cols[j]) out.q[j] = q[j];
  }
  out.user.assign(P, kNaN);
  for (std::size_t i = 0; i < P; ++i)
    if (entry_of[i] != fixed.size()) out.user[i] = u[i];
  return "";
}

FitResult run_fit(const ModelOps& ops, const FitTarget& target, int curve_index, const FitOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::size_t P = static_cast<std::size_t>(ops.n_params);
  FitResult res;
  res.model = ops.name;
  res.param_names = ops.param_names;
  res.n_params = ops.n_params;
  res.params.assign(P, kNaN);
  res.std_errors.assign(P, kNaN);
  res.correlation.assign(P * P, kNaN);
  res.se_method = "none";
  res.window_limited = ops.window_end != nullptr;
  auto finish = [&](FitStatus s, std::string msg) {
    res.status = s;
    res.message = std::move(msg);
    res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return res;
  };
  const bool poisson = opt.error_model == ErrorModel::poisson_increments;
  const std::size_t min_points = std::max<std::size_t>(P + 2, 8);
  HeldParams hp;
  if (const std::string why = hold_params(ops, opt.fixed, hp); !why.empty()) return finish(FitStatus::bad_input, why);
  res.fixed_mask = hp.user_mask;
  res.n_params = ops.n_params - hp.n_user;

  std::vector<const Curve*> selected;
  std::vector<CurveInfo> info;
  if (ops.joint) {
    res.curve_index = -1;
    if (!target.deck) return finish(FitStatus::bad_input, ops.name + " needs FitTarget::deck (aperture_m, wire_width_m)");
    const DeckGeometry& g = *target.deck;
    if (!(std::isfinite(g.aperture_m) && g.aperture_m > 0))
      return finish(FitStatus::bad_input, "deck.aperture_m must be finite and > 0");
    if (!(std::isfinite(g.wire_width_m) && g.wire_width_m >= 0))
      return finish(FitStatus::bad_input, "deck.wire_width_m must be finite and >= 0");
    std::set<double> diameters;
    for (const Curve& c : target.curves) {
      if (std::isnan(c.diameter_m)) continue;  // e.g. the whole-undersize curve
      if (!(std::isfinite(c.diameter_m) && c.diameter_m > 0 && c.diameter_m < g.aperture_m))
        return finish(FitStatus::bad_input,
                      "curve '" + c.label + "': diameter_m must lie in (0, deck.aperture_m) for " + ops.name);
      selected.push_back(&c);
      diameters.insert(c.diameter_m);
      info.push_back({c.diameter_m, g.aperture_m, g.wire_width_m});
    }
    if (diameters.size() < 2)
      return finish(FitStatus::bad_input,
                    ops.name + " needs >= 2 class curves with distinct diameter_m (nu and m are confounded otherwise)");
    res.curve_label = "joint:";
    for (const Curve* c : selected) res.curve_label += " " + c->label;
  } else {
    if (curve_index < 0 || static_cast<std::size_t>(curve_index) >= target.curves.size())
      return finish(FitStatus::bad_input, "curve_index " + std::to_string(curve_index) + " out of range");
    res.curve_index = curve_index;
    const Curve& c = target.curves[static_cast<std::size_t>(curve_index)];
    res.curve_label = c.label;
    selected.push_back(&c);
    CurveInfo ci;
    ci.diameter_m = c.diameter_m;
    if (target.deck) { ci.aperture_m = target.deck->aperture_m; ci.wire_width_m = target.deck->wire_width_m; }
    info.push_back(ci);
  }

  std::vector<PreparedCurve> prepared;
  for (const Curve* c : selected) {
    PreparedCurve pc;
    const CurveCheck chk = prepare_curve(*c, ops.window_end ? 1 : min_points, poisson, pc);
    if (chk.status != FitStatus::ok) return finish(chk.status, chk.message);
    if (ops.window_end) {
      const std::size_t e = ops.window_end(pc.r);
      pc.t_s.resize(e);
      pc.r.resize(e);
      if (!pc.count.empty()) pc.count.resize(e);
      if (!pc.sigma_r.empty()) pc.sigma_r.resize(e);
      if (e < min_points)
        return finish(FitStatus::too_few_points, "curve '" + c->label + "': validity window of " + ops.name +
                                                     " holds " + std::to_string(e) + " sample(s), need " +
                                                     std::to_string(min_points));
    }
    prepared.push_back(std::move(pc));
  }

  const std::size_t n_sigma = static_cast<std::size_t>(
      std::count_if(prepared.begin(), prepared.end(), [](const PreparedCurve& c) { return !c.sigma_r.empty(); }));
  if (n_sigma != 0 && n_sigma != prepared.size())
    return finish(FitStatus::bad_input, "some curves of this joint fit have sigma and others not: chi^2 would mix "
                                        "weighted and unweighted residuals");
  res.weighted = n_sigma != 0;
  ResidualData data = make_data(prepared, info, poisson);
  Core core = solve_core(ops, data, opt, nullptr, hp);
  res.iterations = core.iterations;
  res.n_starts = core.n_starts;
  res.n_starts_best = core.n_best;
  res.termination = core.termination;
  if (core.q.size() != P) return finish(core.status, core.message);

  // Parameters, delta-method SEs.
  std::vector<double> G(P * P);
  ops.to_user(core.q.data(), res.params.data(), G.data());
  for (std::size_t i = 0; i < P; ++i)
    if (res.fixed_mask >> i & 1u) res.params[i] = hp.user[i];  // as given, not through exp(log(v))
  for (std::size_t i = 0; i < P; ++i)
    if (core.fixed.size() == P && core.fixed[i]) res.bound_mask |= (1u << i);
  const bool none_free = res.n_params == 0;
  res.cond_j = core.have_cov && !none_free ? core.cov.cond_scaled : kNaN;
  const bool ambiguous = core.have_cov && (core.cov.rank_deficient || core.cov.cond_scaled >= kCondAmbiguous ||
                                           core.cov.max_abs_corr >= kCorrAmbiguous);
  if (core.have_cov && !ambiguous && !none_free) {
    Eigen::MatrixXd cq = core.cov.cov;
    for (std::size_t i = 0; i < P; ++i)
      for (std::size_t k = 0; k < P; ++k)
        if (!std::isfinite(cq(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k))))
          cq(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = 0.0;
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Gm(
        G.data(), static_cast<Eigen::Index>(P), static_cast<Eigen::Index>(P));
    const Eigen::MatrixXd cu = Gm * cq * Gm.transpose();
    for (std::size_t i = 0; i < P; ++i) {
      if (core.fixed[i] || (res.fixed_mask >> i & 1u)) continue;
      res.std_errors[i] = std::sqrt(std::max(0.0, cu(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i))));
    }
    for (std::size_t i = 0; i < P; ++i)
      for (std::size_t k = 0; k < P; ++k)
        if (std::isfinite(res.std_errors[i]) && std::isfinite(res.std_errors[k]) && res.std_errors[i] > 0 &&
            res.std_errors[k] > 0)
          res.correlation[i * P + k] =
              cu(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) / (res.std_errors[i] * res.std_errors[k]);
    res.se_method = poisson ? "poisson_fisher" : !res.weighted ? "ols_wald" : opt.absolute_sigma ? "wls_absolute" : "wls_wald";
  }

  // Metrics on R over the fitted points.
  double sse = 0.0, chi2 = 0.0, maxe = 0.0, sum_r = 0.0, num = 0.0, den = 0.0;
  std::size_t npts = 0;
  for (std::size_t c = 0; c < prepared.size(); ++c) {
    double prev_e = kNaN;
    for (std::size_t i = 0; i < prepared[c].t_s.size(); ++i) {
      const double e = ops.predict(core.q.data(), prepared[c].t_s[i], info[c]) - prepared[c].r[i];
      sse += e * e;
      const double z = prepared[c].sigma_r.empty() ? e : e / prepared[c].sigma_r[i];
      chi2 += z * z;
      maxe = std::max(maxe, std::abs(e));
      sum_r += prepared[c].r[i];
      den += e * e;
      if (std::isfinite(prev_e)) num += e * prev_e;
      prev_e = e;
      ++npts;
    }
  }
  const double N = static_cast<double>(npts);
  double sst = 0.0;
  for (const auto& pc : prepared)
    for (double v : pc.r) sst += (v - sum_r / N) * (v - sum_r / N);
  res.n_points = static_cast<int>(npts);
  res.sse = sse;
  res.chi2 = chi2;
  res.rmse = std::sqrt(sse / N);
  res.max_abs_err = maxe;
  res.r2 = sst > 0 ? 1.0 - sse / sst : kNaN;
  res.lag1_autocorr = den > 0 ? num / den : kNaN;
  const double p = static_cast<double>(res.n_params);
  if (poisson || (res.weighted && opt.absolute_sigma)) {
    // -2 ln L up to a parameter-free constant: the deviance, or chi^2 with known sigmas.
    const double m2ll = poisson ? core.deviance : chi2;
    res.aic = m2ll + 2.0 * p;
    res.aicc = res.aic + 2.0 * p * (p + 1.0) / (N - p - 1.0);
    res.bic = m2ll + p * std::log(N);
  } else {
    const double k = p + 1.0;
    const double ll = N * std::log(std::max(chi2 / N, 1e-30));
    res.aic = ll + 2.0 * k;
    res.aicc = res.aic + 2.0 * k * (k + 1.0) / (N - k - 1.0);
    res.bic = ll + k * std::log(N);
  }
  if (!res.window_limited) {
    res.t50_rel_err = passage_error(ops, core.q, prepared, info, 0.5);
    res.t90_rel_err = passage_error(ops, core.q, prepared, info, 0.9);
  }

  FitStatus status = core.status;
  std::string message = core.message;
  if (status == FitStatus::ok && res.rmse > opt.poor_fit_rmse) {
    std::ostringstream m;
    m << "RMSE " << res.rmse << " on R exceeds " << opt.poor_fit_rmse;
    status = FitStatus::poor_fit;
    message = m.str();
  }
  if (status == FitStatus::ok && res.bound_mask != 0) {
    status = FitStatus::at_bound;
    message = "parameter(s) at a bound (mask " + std::to_string(res.bound_mask) + "); their SEs are NaN";
  }
  if (status == FitStatus::ok && ambiguous) {
    std::ostringstream m;
    m << "ill-conditioned: cond(J) = " << core.cov.cond_scaled << ", max |corr| = " << core.cov.max_abs_corr;
    status = FitStatus::ambiguous;
    message = m.str();
  }

  if (status != FitStatus::ok && ops.diagnose) {
    const std::string why = ops.diagnose(StartData{&prepared, info}, core.q.data());
    if (!why.empty()) message = why + (message.empty() ? "" : "; ") + message;
  }

  if (opt.predictive && usable(status) && !res.window_limited) {
    std::vector<PreparedCurve> half;
    bool enough = true;
    for (const auto& pc : prepared) {
      const double t_mid = pc.t_s.front() + 0.5 * (pc.t_s.back() - pc.t_s.front());
      PreparedCurve h = pc;
      std::size_t e = 0;
      while (e < pc.t_s.size() && pc.t_s[e] <= t_mid) ++e;
      h.t_s.resize(e);
      h.r.resize(e);
      if (!h.count.empty()) h.count.resize(e);
      if (!h.sigma_r.empty()) h.sigma_r.resize(e);
      enough = enough && e >= min_points && e < pc.t_s.size();
      half.push_back(std::move(h));
    }
    if (enough) {
      ResidualData hd = make_data(half, info, poisson);
      FitOptions ho = opt;
      // Start from the full-data optimum (a perturbation of the same problem); the data-driven start
      // is tried only if that solve fails.
      ho.n_starts = std::min(opt.n_starts, 2);
      ho.n_agree_stop = 1;
      Core hc = solve_core(ops, hd, ho, &core.q, hp);
      res.iterations += hc.iterations;
      if (hc.q.size() == P && (hc.status == FitStatus::ok || hc.status == FitStatus::not_converged)) {
        double s2 = 0.0;
        std::size_t m = 0;
        for (std::size_t c = 0; c < prepared.size(); ++c)
          for (std::size_t i = half[c].t_s.size(); i < prepared[c].t_s.size(); ++i, ++m) {
            const double e = ops.predict(hc.q.data(), prepared[c].t_s[i], info[c]) - prepared[c].r[i];
            s2 += e * e;
          }
        res.pred_rmse = std::sqrt(s2 / static_cast<double>(m));
        res.pred_t90_rel_err = passage_error(ops, hc.q, prepared, info, 0.9);
        if (hc.status != FitStatus::ok) message += (message.empty() ? "" : "; ") + std::string("predictive refit: ") + hc.message;
      } else {
        message += (message.empty() ? "" : "; ") + std::string("predictive refit failed: ") +
                   std::string(to_string(hc.status)) + " " + hc.message;
      }
    }
  }
  return finish(status, message);
}

}  // namespace sievebench::fitting
