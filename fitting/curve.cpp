#include "fitting/curve.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace sievebench::fitting {

Curve curve_from_remaining(std::vector<double> t_s, std::vector<double> remaining, std::string label) {
  Curve c;
  c.t_s = std::move(t_s);
  c.remaining = std::move(remaining);
  c.label = std::move(label);
  return c;
}

bool looks_like_fraction(const std::vector<double>& remaining) {
  if (remaining.empty() || std::abs(remaining.front() - 1.0) > 1e-9) return false;
  return std::all_of(remaining.begin(), remaining.end(), [](double v) { return v <= 1.0 + 1e-9; });
}

Curve combine_by_mass(const std::vector<Curve>& classes, std::string label) {
  if (classes.empty()) throw std::invalid_argument("combine_by_mass: no class curves");
  Curve out;
  out.label = std::move(label);
  out.t_s = classes.front().t_s;
  out.remaining.assign(out.t_s.size(), 0.0);
  out.initial = 0.0;
  bool counts = true, sigmas = true;
  for (const Curve& c : classes) {
    counts = counts && c.remaining_count.size() == c.t_s.size();
    sigmas = sigmas && !c.sigma.empty() && c.sigma.size() == c.t_s.size();
  }
  if (counts) out.remaining_count.assign(out.t_s.size(), 0.0);
  if (sigmas) out.sigma.assign(out.t_s.size(), 0.0);
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const Curve& c = classes[k];
    const std::string name = c.label.empty() ? "class " + std::to_string(k) : c.label;
    if (c.t_s != out.t_s || c.remaining.size() != c.t_s.size())
      throw std::invalid_argument("combine_by_mass: curve '" + name +
                                  "' does not share the sample times t_s of the first curve");
    const double w0 = std::isnan(c.initial) ? (c.remaining.empty() ? kNaN : c.remaining.front()) : c.initial;
    if (!std::isfinite(w0) || w0 < 0.0)
      throw std::invalid_argument("combine_by_mass: curve '" + name + "' has no usable initial mass");
    out.initial += w0;
    for (std::size_t i = 0; i < c.t_s.size(); ++i) {
      out.remaining[i] += c.remaining[i];
      if (counts) out.remaining_count[i] += c.remaining_count[i];
      if (sigmas) out.sigma[i] += c.sigma[i] * c.sigma[i];
    }
  }
  for (double& v : out.sigma) v = std::sqrt(v);
  return out;
}

double noise_sigma(const std::vector<double>& r) {
  if (r.size() < 3) return 0.0;
  std::vector<double> d(r.size() - 1);
  for (std::size_t i = 1; i < r.size(); ++i) d[i - 1] = r[i] - r[i - 1];
  auto median = [](std::vector<double> v) {
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
    return v[m];
  };
  const double med = median(d);
  for (double& x : d) x = std::abs(x - med);
  return 1.4826 * median(d) / std::sqrt(2.0);
}

double observed_passage_time(const std::vector<double>& t, const std::vector<double>& r, double x) {
  const double level = 1.0 - x;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (r[i] <= level) {
      if (i == 0) return t[0];
      const double f = (r[i - 1] - level) / (r[i - 1] - r[i]);
      return t[i - 1] + f * (t[i] - t[i - 1]);
    }
  }
  return kNaN;
}

namespace {

CurveCheck fail(FitStatus s, const std::string& label, const std::string& what) {
  return {s, (label.empty() ? std::string("curve") : "curve '" + label + "'") + ": " + what};
}

}  // namespace

CurveCheck prepare_curve(const Curve& in, std::size_t min_points, bool need_counts, PreparedCurve& out) {
  const std::string& L = in.label;
  const std::size_t n = in.t_s.size();
  if (in.remaining.size() != n)
    return fail(FitStatus::bad_input, L, "t_s and remaining differ in length");
  const bool have_counts = !in.remaining_count.empty();
  if (have_counts && in.remaining_count.size() != n)
    return fail(FitStatus::bad_input, L, "remaining_count differs in length from t_s");
  if (need_counts && !have_counts)
    return fail(FitStatus::bad_input, L, "the Poisson increment error model needs remaining_count");
  if (n == 0) return fail(FitStatus::too_few_points, L, "no samples");
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bad += !std::isfinite(in.t_s[i]) || !std::isfinite(in.remaining[i]) ||
           (have_counts && !std::isfinite(in.remaining_count[i]));
  }
  if (bad > 0) return fail(FitStatus::bad_input, L, std::to_string(bad) + " non-finite sample(s)");
  if (!std::isnan(in.initial) && !std::isfinite(in.initial))
    return fail(FitStatus::bad_input, L, "initial amount is not finite");
  const bool have_sigma = !in.sigma.empty();
  if (have_sigma && in.sigma.size() != n) return fail(FitStatus::bad_input, L, "sigma differs in length from t_s");
  if (have_sigma && need_counts)
    return fail(FitStatus::bad_input, L, "sigma (measurement uncertainties) applies to residual least squares only");
  for (std::size_t i = 0; i < (have_sigma ? n : 0); ++i) {
    if (!(std::isfinite(in.sigma[i]) && in.sigma[i] > 0.0))
      return fail(FitStatus::bad_input, L, "sigma must be finite and > 0 (sample " + std::to_string(i) + ")");
  }

  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return in.t_s[a] < in.t_s[b]; });
  if (in.t_s[order.front()] < 0.0) return fail(FitStatus::bad_input, L, "negative sample time");
  for (std::size_t i = 0; i < n; ++i) {
    if (in.remaining[i] < 0.0 || (have_counts && in.remaining_count[i] < 0.0))
      return fail(FitStatus::bad_input, L, "negative remaining amount at t_s = " + std::to_string(in.t_s[i]));
  }
  // Average duplicate times.
  std::vector<double> t, w, c, sg;
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k;
    double sw = 0.0, sc = 0.0, sp = 0.0;  // sp: sum of precisions 1/sigma^2
    while (e < n && in.t_s[order[e]] == in.t_s[order[k]]) {
      const double prec = have_sigma ? 1.0 / (in.sigma[order[e]] * in.sigma[order[e]]) : 1.0;
      sw += prec * in.remaining[order[e]];
      sp += prec;
      if (have_counts) sc += in.remaining_count[order[e]];
      ++e;
    }
    const double m = static_cast<double>(e - k);
    t.push_back(in.t_s[order[k]]);
    w.push_back(sw / sp);
    if (have_counts) c.push_back(sc / m);
    if (have_sigma) sg.push_back(1.0 / std::sqrt(sp));
    k = e;
  }
  const double w0 = std::isnan(in.initial) ? w.front() : in.initial;
  if (!(w0 > 0.0)) {
    const bool all_zero = std::all_of(w.begin(), w.end(), [](double v) { return v == 0.0; });
    return fail(FitStatus::bad_input, L,
                all_zero ? "all-zero remaining mass (W0 = 0): nothing to normalise"
                         : "initial amount W0 <= 0");
  }
  out = PreparedCurve{};
  out.label = in.label;
  out.diameter_m = in.diameter_m;
  out.t_s = t;
  if (need_counts) {
    if (t.front() != 0.0)
      return fail(FitStatus::bad_input, L, "the Poisson increment error model needs a sample at t_s = 0");
    out.n0 = c.front();
    if (!(out.n0 > 0.0)) return fail(FitStatus::bad_input, L, "remaining_count at t_s = 0 is not positive");
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (std::abs(c[i] - std::round(c[i])) > 1e-9)
        return fail(FitStatus::bad_input, L, "remaining_count is not an integer count");
      if (i > 0 && c[i] > c[i - 1])
        return fail(FitStatus::non_monotone, L, "remaining_count increases at t_s = " + std::to_string(t[i]));
    }
    out.count = c;
    for (double v : c) out.r.push_back(v / out.n0);
  } else {
    for (double v : w) out.r.push_back(v / w0);
    for (double v : sg) out.sigma_r.push_back(v / w0);
  }
  if (out.t_s.size() < min_points)
    return fail(FitStatus::too_few_points, L,
                std::to_string(out.t_s.size()) + " distinct sample(s), need at least " + std::to_string(min_points));

  const std::vector<double>& r = out.r;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (out.t_s[i] > 0.0) {
      if (r[i] < 0.01)
        return fail(FitStatus::instant_passage, L,
                    "R < 0.01 at the first sample after t = 0 (t_s = " + std::to_string(out.t_s[i]) +
                        "): only a lower bound on the rate is identifiable");
      break;
    }
  }
  const double sigma = noise_sigma(r);
  const double rise_tol = std::max(0.05, 8.0 * sigma);
  double running_min = r.front();
  for (std::size_t i = 1; i < r.size(); ++i) {
    if (r[i] - running_min > rise_tol) {
      std::ostringstream m;
      m << "R rises by " << r[i] - running_min << " above its running minimum at t_s = " << out.t_s[i]
        << " (tolerance " << rise_tol << ")";
      return fail(FitStatus::non_monotone, L, m.str());
    }
    running_min = std::min(running_min, r[i]);
  }
  const double drop = r.front() - *std::min_element(r.begin(), r.end());
  if (drop < std::max(3.0 * sigma, 0.01)) {
    std::ostringstream m;
    m << "total drop of R is " << drop << " (< max(3 sigma, 0.01)): no passage to fit";
    return fail(FitStatus::no_passage, L, m.str());
  }
  return {};
}

}  // namespace sievebench::fitting
