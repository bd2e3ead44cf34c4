#include "fitting/select.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace sievebench::fitting {

namespace {

constexpr double kNaNd = std::numeric_limits<double>::quiet_NaN();

double median(std::vector<double> v) {
  if (v.empty()) return kNaNd;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::vector<RankedFit> rank_within_run(const std::vector<FitResult>& fits) {
  std::vector<RankedFit> out(fits.size());
  std::vector<std::size_t> ok;
  int n_ranked = 0;
  for (std::size_t i = 0; i < fits.size(); ++i) {
    out[i].model = fits[i].model;
    out[i].status = fits[i].status;
    out[i].aicc = fits[i].aicc;
    if (fits[i].window_limited) {
      out[i].delta_aicc = kNaNd;
      out[i].akaike_weight = kNaNd;
      continue;
    }
    ++n_ranked;
    out[i].failed = !usable(fits[i].status) || !std::isfinite(fits[i].aicc);
    if (!out[i].failed) ok.push_back(i);
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i : ok) best = std::min(best, fits[i].aicc);
  double wsum = 0.0;
  for (std::size_t i : ok) {
    out[i].delta_aicc = fits[i].aicc - best;
    wsum += std::exp(-0.5 * out[i].delta_aicc);
  }
  for (std::size_t i : ok) {
    out[i].akaike_weight = std::exp(-0.5 * out[i].delta_aicc) / wsum;
    int rank = 1;
    for (std::size_t j : ok) rank += fits[j].aicc < fits[i].aicc;
    out[i].rank = rank;
  }
  for (std::size_t i = 0; i < fits.size(); ++i) {
    if (out[i].failed) {
      out[i].rank = n_ranked;
      out[i].delta_aicc = kNaNd;
      out[i].akaike_weight = 0.0;
    }
  }
  return out;
}

std::vector<ModelSummary> summarize_across_runs(const std::vector<RunFits>& runs) {
  struct Acc {
    ModelSummary s;
    double rank_sum = 0, weight_sum = 0;
    int wins = 0;
    std::vector<double> rmse, pred, t90;
  };
  std::vector<Acc> acc;
  std::map<std::string, std::size_t> index;
  for (const RunFits& run : runs) {
    const std::vector<RankedFit> ranked = rank_within_run(run.fits);
    for (std::size_t i = 0; i < run.fits.size(); ++i) {
      const FitResult& f = run.fits[i];
      auto [it, inserted] = index.emplace(f.model, acc.size());
      if (inserted) {
        acc.emplace_back();
        acc.back().s.model = f.model;
      }
      Acc& a = acc[it->second];
      ++a.s.n_runs;
      if (!usable(f.status)) ++a.s.n_failures;
      if (!f.window_limited) {
        ++a.s.n_ranked;
        a.rank_sum += ranked[i].rank;
        a.weight_sum += ranked[i].akaike_weight;
        a.wins += ranked[i].rank == 1 && !ranked[i].failed;
      }
      if (usable(f.status)) {
        if (std::isfinite(f.rmse)) a.rmse.push_back(f.rmse);
        if (std::isfinite(f.pred_rmse)) a.pred.push_back(f.pred_rmse);
        if (std::isfinite(f.t90_rel_err)) a.t90.push_back(std::abs(f.t90_rel_err));
      }
    }
  }
  std::vector<ModelSummary> out;
  for (Acc& a : acc) {
    ModelSummary s = a.s;
    const double nr = static_cast<double>(s.n_ranked);
    s.mean_rank = s.n_ranked ? a.rank_sum / nr : kNaNd;
    s.win_rate = s.n_ranked ? a.wins / nr : kNaNd;
    s.mean_akaike_weight = s.n_ranked ? a.weight_sum / nr : kNaNd;
    s.median_rmse = median(a.rmse);
    s.median_pred_rmse = median(a.pred);
    s.median_abs_t90_rel_err = median(a.t90);
    out.push_back(s);
  }
  return out;
}

std::vector<GroupSummary> summarize_by_group(const std::vector<RunFits>& runs) {
  std::vector<GroupSummary> out;
  std::vector<std::vector<RunFits>> members;
  std::map<std::string, std::size_t> index;
  for (const RunFits& r : runs) {
    auto [it, inserted] = index.emplace(r.group, out.size());
    if (inserted) {
      out.push_back({r.group, {}});
      members.emplace_back();
    }
    members[it->second].push_back(r);
  }
  for (std::size_t g = 0; g < out.size(); ++g) out[g].models = summarize_across_runs(members[g]);
  return out;
}

}  // namespace sievebench::fitting
