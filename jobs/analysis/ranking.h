// Model ranking over stored fits (docs/fitting.md §5.7): every model against every fitted curve of every
// run of a sweep, overall and broken down by each swept parameter value (the job's axes_json).
//
// One comparison = one (run, scope) with its fits; fitting::rank_within_run ranks the models by AICc
// inside it (failures get the worst rank, never a dropped row). Joint fits (gaudin_trials, stored at
// scope -1 with extra_json.joint) are fitted to other data than the whole-undersize curve, so they are
// counted (runs, failures, medians) but not ranked, like window-limited fits.
//
// The replicate-aware benchmark (jobs::benchmark, what `sievebench rank` prints) is below: it
// compares models per (point, curve) block by their cross-seed predictive error, with bootstrap
// confidence intervals over points, the Friedman test and Holm-corrected Wilcoxon groups.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "fitting/benchmark_stats.h"
#include "fitting/select.h"

namespace sievebench::db {
class Connection;
}

namespace sievebench::jobs {

enum class RankScope {
  all,        // every class scope and the whole undersize: one comparison each
  undersize,  // scope -1 only (one comparison per run)
  classes,    // size-class scopes only
  intervals,  // sieve-interval curves only (interval_fits; runs with /output/sieve_intervals_m)
};

struct RankingOptions {
  std::optional<db::SweepId> sweep;  // default: every sweep
  RankScope scope = RankScope::all;
  // Breakdown parameter: an axis JSON Pointer (/motion/frequency_hz) or its last token
  // (frequency_hz); empty = every swept parameter. std::runtime_error if no axis matches.
  std::string by;
};

struct ParameterRanking {
  std::string parameter;                      // axis JSON Pointer
  std::vector<fitting::GroupSummary> groups;  // group = the value's JSON text, ascending if numeric
};

struct Ranking {
  int n_runs = 0;
  int n_comparisons = 0;
  std::vector<fitting::ModelSummary> models;  // registry order of first appearance
  std::vector<ParameterRanking> by_parameter;
};

// From already loaded comparisons (RunFits::group unused here).
Ranking rank_comparisons(const std::vector<fitting::RunFits>& comparisons);

// Fits of one fitting::fit_models call (one curve = one comparison; joint fits unranked), e.g. of a
// measured CSV batch (`sievebench fit-csv`).
Ranking rank_results(const std::vector<fitting::FitResult>& fits);

Ranking rank_stored_fits(db::Connection& c, const RankingOptions& options);

// On the database at `db_path` (read-only). `sweep_name_or_id` empty = every sweep.
Ranking rank_database(const std::string& db_path, const std::string& sweep_name_or_id, RankingOptions options);

// The model with the lowest mean rank (ties: higher win rate, then registry order); empty if none
// was ranked.
std::string best_model(const std::vector<fitting::ModelSummary>& models);

// ---- replicate-aware benchmark ----------------------------------------------------------------
//
// Structure. A point is the set of runs whose job scenes are identical except /run/seed
// (db::list_run_points); a block is one (point, curve): a size class that can pass the deck, or the
// whole undersize. Every model is scored once per block; the blocks are the units of the ranks and
// of the Friedman test, the points the units of the bootstrap.
//
// Scores (BenchmarkScore):
// * cross_seed (default): for every ordered pair of seeds (i, j), i != j, the model fitted to seed i
//   is evaluated on seed j's curve of the block; block score = sqrt(mean over pairs of the mean
//   squared difference over the block's common time grid). Needs >= 2 seeds (single-seed blocks are
//   skipped and counted). The in-sample error (i = j) is reported beside it.
// * aicc: per seed, delta AICc = AICc - min AICc over the models of that run and curve; block score
//   = mean over seeds. In-sample and optimistic (autocorrelated residuals inflate AICc gaps); joint
//   and windowed fits have no comparable AICc and are left out.
// All models are evaluated on the same per-class data: a joint fit (gaudin_trials, one parameter set
// for every class) predicts each class curve from its diameter and the whole undersize as the mass-
// weighted sum of its class predictions; a windowed fit (power_law) is evaluated over the full curve
// like every other model. Predictions are clamped to the physical range 0 <= R <= 1. A model with
// no evaluable fit (no finite parameters: bad input, too few points, ...) on some seed of a block gets
// the block's worst rank (a failure is never a dropped row); poor_fit fits are evaluated as they are.
//
// Noise floor per block: fitting::stats::noise_floor over the seeds' curves. The error is divided by
// its `sigma` (the replicate standard deviation, RMS over t): the expected cross-seed error of the
// true mean curve, so error_over_noise_floor ~ 1 is as good as the DEM can tell.
enum class BenchmarkScore { cross_seed, aicc };

struct BenchmarkOptions {
  std::optional<db::SweepId> sweep;  // default: every sweep
  RankScope scope = RankScope::all;
  std::string by;                    // breakdown axis as in RankingOptions::by ("" = every axis)
  BenchmarkScore score = BenchmarkScore::cross_seed;
  int n_resamples = 2000;            // cluster bootstrap resamples (>= 1000 for stable 95 % bounds)
  std::uint64_t seed = 20261217;     // bootstrap seed: same data + seed = same intervals
  double alpha = 0.05;               // family-wise level of the post-hoc tests
  bool breakdown = true;             // also benchmark per value of each swept parameter
};

struct ModelBenchmark {
  std::string model;
  int n_blocks = 0;                 // blocks in which it was ranked
  int n_failures = 0;               // of those, blocks where it had no evaluable fit on some seed
  double mean_rank = fitting::kNaN; // 1 = best
  double mean_rank_lo = fitting::kNaN, mean_rank_hi = fitting::kNaN;  // 95 % cluster bootstrap
  double win_rate = fitting::kNaN;  // fraction of blocks it wins (ties share the win)
  double win_rate_lo = fitting::kNaN, win_rate_hi = fitting::kNaN;
  double cross_seed_error = fitting::kNaN;        // median over blocks of the block score (cross_seed)
  double in_sample_rmse = fitting::kNaN;          // median over blocks of the seeds' own RMSE
  double error_over_noise_floor = fitting::kNaN;  // median over blocks of score / block sigma
  double mean_delta_aicc = fitting::kNaN;         // aicc score: mean block score
  int group = 0;                                  // 0 = the best indistinguishable group
};

struct BlockNoise {
  int point = 0;
  std::string point_label;  // the point's swept axis values, e.g. frequency_hz=20 amplitude_m=0.0015
  int scope = 0;            // size class index or db::kScopeAllUndersize
  std::string curve;
  int n_seeds = 0;
  double loo_rms = fitting::kNaN, loo_max = fitting::kNaN, sigma = fitting::kNaN;
};

// Seed-to-seed spread of one model parameter, over blocks (point, fit scope) with >= 2 usable seeds:
// medians over those blocks of the seed mean, the seed-to-seed SD and the Wald SE of the fits.
struct ParameterSpread {
  std::string model, parameter;
  int n_blocks = 0;
  double mean = fitting::kNaN, seed_sd = fitting::kNaN, median_wald_se = fitting::kNaN;
  double sd_over_se = fitting::kNaN;  // seed_sd / median_wald_se: >> 1 = the Wald SE is too small
};

struct ModelGroup {
  std::vector<std::string> models;  // by mean rank
  double p = fitting::kNaN;         // smallest Holm-adjusted p between its leader and a member
};

struct Benchmark {
  std::string score;          // "cross_seed" or "aicc"
  int n_runs = 0, n_points = 0, n_blocks = 0;
  int n_seeds = 0;            // the fewest seeds of any ranked point
  int n_skipped_blocks = 0;   // blocks left out (cross_seed: only one seed)
  double noise_floor = fitting::kNaN;  // RMS over ranked blocks of their sigma
  double friedman_chi2 = fitting::kNaN, friedman_p = fitting::kNaN;
  double iman_davenport_f = fitting::kNaN, iman_davenport_p = fitting::kNaN;
  double nemenyi_cd = fitting::kNaN;   // critical difference of mean ranks at alpha 0.05 (k <= 10)
  bool too_few_points = false;         // see `verdict`
  std::string verdict;                 // one plain sentence on what the data can tell
  std::vector<ModelBenchmark> models;  // by mean rank
  std::vector<ModelGroup> groups;      // groups[g] = models with group g
  std::vector<BlockNoise> noise;
  std::vector<ParameterSpread> spread;
};

struct BenchmarkBreakdown {
  std::string parameter;  // axis JSON Pointer
  std::string value;      // JSON text of the value
  Benchmark benchmark;
};

struct BenchmarkReport {
  Benchmark overall;
  std::vector<BenchmarkBreakdown> by_parameter;
};

// Pure core (tests feed it synthetic sweeps). One seed of one block: the observed curve R on the
// block's common time grid and, per model, what its fit to this seed predicts on the same grid.
struct SeedModelFit {
  bool evaluable = false;          // finite parameters: the curve can be evaluated
  std::vector<double> predicted;   // R on the block grid (evaluable only)
  double aicc = fitting::kNaN;     // finite only when AICc-comparable and usable
};
struct BlockData {
  int point = 0;                   // 0..n_points-1
  std::string point_label;
  int scope = 0;
  std::string curve;
  std::vector<std::vector<double>> observed;   // [seed][t]
  std::vector<std::vector<SeedModelFit>> fits; // [model][seed], models as passed to benchmark_blocks
};
// One fitted parameter of one seed, for the spread table.
struct ParameterSample {
  int point = 0, scope = 0;
  std::string model, parameter;
  double value = fitting::kNaN, wald_se = fitting::kNaN;
};

Benchmark benchmark_blocks(const std::vector<std::string>& models, const std::vector<BlockData>& blocks,
                           const BenchmarkOptions& options);
std::vector<ParameterSpread> parameter_spread(const std::vector<ParameterSample>& samples);

// THE benchmark of stored fits (what `sievebench rank` prints, and what `predict` uses for its
// default model: the first model of groups[0]). std::runtime_error for an unknown --by axis.
BenchmarkReport benchmark(db::Connection& c, const BenchmarkOptions& options);
// On the database at `db_path` (read-only); `sweep_name_or_id` empty = every sweep.
BenchmarkReport benchmark_database(const std::string& db_path, const std::string& sweep_name_or_id,
                                   BenchmarkOptions options);

// Seed-to-seed spread at the operating point of one job (`sievebench show JOB`): every run of the
// same point (same scene except /run/seed, any sweep), per (fit scope, model, parameter) over the
// usable fits: this job's value, the mean over seeds, the seed-to-seed SD and the median Wald SE.
struct PointParameterSpread {
  int scope = 0;
  std::string model, parameter;
  int n_seeds = 0;
  double this_run = fitting::kNaN, mean = fitting::kNaN, seed_sd = fitting::kNaN, median_wald_se = fitting::kNaN;
};
std::vector<PointParameterSpread> point_parameter_spread(db::Connection& c, db::JobId job);
std::vector<PointParameterSpread> point_parameter_spread(const std::string& db_path, db::JobId job);

// Models of the best group (group 0), best mean rank first; empty when nothing was ranked.
std::vector<std::string> best_group(const Benchmark& b);

}  // namespace sievebench::jobs
