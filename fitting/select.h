#pragma once

#include <string>
#include <vector>

#include "fitting/fit_result.h"

namespace sievebench::fitting {

// Within one run and one curve scope: models ranked by AICc (1 = best). Rules (docs/fitting.md §5.7):
// usable fits (ok, at_bound, ambiguous) are ranked by AICc, ties share the lower rank; every failed
// fit gets the worst rank (= number of ranked models), never a dropped row; window-limited fits
// (power_law) are fitted to other data and are not ranked (rank 0, weight NaN).
// delta_aicc = AICc - min AICc; Akaike weight w = exp(-delta/2) / sum exp(-delta_j/2) over usable fits
// (0 for failures).
struct RankedFit {
  std::string model;
  FitStatus status = FitStatus::bad_input;
  double aicc = 0.0;
  double delta_aicc = 0.0;
  double akaike_weight = 0.0;
  int rank = 0;
  bool failed = false;
};
// `fits` must all describe the same data (one run, one curve_index); order is preserved.
std::vector<RankedFit> rank_within_run(const std::vector<FitResult>& fits);

// Fits of one run for one curve scope, with the caller's grouping key (e.g. a swept parameter value).
struct RunFits {
  std::string run_key;
  std::string group;
  std::vector<FitResult> fits;
};

// Per model over runs (failures included as worst rank; window-limited models have no rank).
struct ModelSummary {
  std::string model;
  int n_runs = 0;                     // runs in which this model was fitted
  int n_ranked = 0;                   // runs in which it received a rank
  double mean_rank = 0.0;             // NaN when never ranked
  double win_rate = 0.0;              // fraction of ranked runs with rank 1
  double mean_akaike_weight = 0.0;
  int n_failures = 0;                 // runs with a non-usable status
  double median_rmse = 0.0;           // over usable fits, NaN when none
  double median_pred_rmse = 0.0;      // over usable fits with a predictive error, NaN when none
  double median_abs_t90_rel_err = 0.0;
};
// Models in order of first appearance.
std::vector<ModelSummary> summarize_across_runs(const std::vector<RunFits>& runs);

struct GroupSummary {
  std::string group;
  std::vector<ModelSummary> models;
};
// summarize_across_runs per distinct RunFits::group, groups in order of first appearance.
std::vector<GroupSummary> summarize_by_group(const std::vector<RunFits>& runs);

}  // namespace sievebench::fitting
