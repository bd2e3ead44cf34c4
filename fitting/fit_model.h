#pragma once

// Template glue from a model struct (fitting/models/*.h) to the type-erased engine. Include only from
// fitting/model_registry.cpp: every AutoDiffCostFunction instantiation costs compile time.

#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>

#include "fitting/engine.h"

namespace sievebench::fitting {

template <class M>
struct ResidualFunctor {
  const ResidualData* d;
  template <class T>
  bool operator()(const T* q, T* res) const {
    std::size_t j = 0;
    for (std::size_t c = 0; c < d->curves.size(); ++c) {
      const PreparedCurve& pc = d->curves[c];
      const CurveInfo& ci = d->info[c];
      const std::size_t n = pc.t_s.size();
      if (!d->poisson) {
        for (std::size_t i = 0; i < n; ++i, ++j)
          res[j] = (M::residual_fraction(q, pc.t_s[i], ci) - T(pc.r[i])) * d->weights[j];
      } else {
        T prev = M::residual_fraction(q, pc.t_s[0], ci);
        for (std::size_t i = 1; i < n; ++i, ++j) {
          const T s = M::residual_fraction(q, pc.t_s[i], ci);
          const T mu = pc.n0 * (prev - s);
          res[j] = (T(pc.count[i - 1] - pc.count[i]) - mu) * d->weights[j];
          prev = s;
        }
        res[j] = (T(pc.count[n - 1]) - pc.n0 * prev) * d->weights[j];
        ++j;
      }
    }
    return true;
  }
};

template <class M>
struct OpsFor {
  static constexpr int P = M::kNumParams;
  using Jet = ceres::Jet<double, P>;

  static ceres::CostFunction* make_cost(const ResidualData* d) {
    return new ceres::AutoDiffCostFunction<ResidualFunctor<M>, ceres::DYNAMIC, P>(
        new ResidualFunctor<M>{d}, static_cast<int>(d->n_residuals));
  }
  static double predict(const double* q, double t_s, const CurveInfo& c) { return M::residual_fraction(q, t_s, c); }
  static void gradient(const double* q, double t_s, const CurveInfo& c, double* value, double* grad) {
    Jet qj[P];
    for (int i = 0; i < P; ++i) qj[i] = Jet(q[i], i);
    const Jet r = M::residual_fraction(qj, t_s, c);
    *value = r.a;
    for (int i = 0; i < P; ++i) grad[i] = r.v[i];
  }
  static void to_user(const double* q, double* u, double* du_dq) {
    Jet qj[P], uj[P];
    for (int i = 0; i < P; ++i) qj[i] = Jet(q[i], i);
    M::to_user(qj, uj);
    for (int i = 0; i < P; ++i) {
      u[i] = uj[i].a;
      for (int k = 0; k < P; ++k) du_dq[i * P + k] = uj[i].v[k];
    }
  }
  static std::size_t window_end(const std::vector<double>& r) {
    if constexpr (requires { M::window_end(r); }) return M::window_end(r);
    return r.size();
  }
  static ModelOps ops() {
    ModelOps o;
    o.name = std::string(M::kName);
    for (auto n : M::kParamNames) o.param_names.emplace_back(n);
    o.n_params = P;
    o.joint = M::kJoint;
    if constexpr (requires(const std::vector<double>& r) { M::window_end(r); }) o.window_end = &window_end;
    o.make_cost = &make_cost;
    o.predict = &predict;
    o.to_user = &to_user;
    o.to_internal = &M::to_internal;
    o.example.assign(M::kExample.begin(), M::kExample.end());
    o.initial_guess = &M::initial_guess;
    if constexpr (requires(const StartData& sd, const double* q) { M::diagnose(sd, q); }) o.diagnose = &M::diagnose;
    const auto lo = M::lower(), hi = M::upper();
    o.lower.assign(lo.begin(), lo.end());
    o.upper.assign(hi.begin(), hi.end());
    return o;
  }
  static const ModelOps& the_ops() {
    static const ModelOps kOps = ops();
    return kOps;
  }
  static FitResult fit(const FitTarget& target, int curve_index, const FitOptions& opt) {
    return run_fit(the_ops(), target, curve_index, opt);
  }
  static std::string check_fixed(const std::vector<FixedParam>& fixed, std::size_t* bad_index) {
    HeldParams h;
    return hold_params(the_ops(), fixed, h, bad_index);
  }
};

}  // namespace sievebench::fitting
