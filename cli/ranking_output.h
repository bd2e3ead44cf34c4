// The model-ranking report shared by `sievebench rank`, `fit-csv` and `demo`: per-model summary
// (mean rank, win rate, failures, median RMSE and predictive error) and the breakdown by swept
// parameter value, as tables in the --format choices.
#pragma once

#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "cli/table.h"
#include "jobs/analysis/ranking.h"

namespace sievebench::cli {

// One row per model, best mean rank first (unranked models last). Columns: model, comparisons,
// ranked, mean_rank, win_rate, mean_akaike_weight, failures, median_rmse, median_pred_rmse,
// median_abs_t90_rel_err, note ("joint/windowed: not ranked" when never ranked).
Table model_summary_table(const std::vector<fitting::ModelSummary>& models);

// One row per (parameter, value, model); `best` = 1 on the row of the group's winner
// (jobs::best_model), else 0.
Table breakdown_table(const jobs::Ranking& ranking);

// Named tables: table format = "<name>:" heading + aligned table + blank line; csv = the tables in
// order separated by one empty line; json = one object {"<name>": [rows...], ...}.
void print_sections(const std::vector<std::pair<std::string, Table>>& sections, Format format, std::ostream& out);

// The replicate-aware benchmark (`sievebench rank`, `demo`):
// * table: a header (runs, points x seeds, blocks, score, noise floor, Friedman / Iman-Davenport,
//   verdict), the groups in plain words, then the tables models, parameter_spread, noise_floor and
//   by_parameter (each breakdown value with its own verdict and groups); numbers to 4 significant
//   digits;
// * csv: ONE table per output: by default every section in one table with a `section` column
//   (summary, model, parameter_spread, noise_floor) and the union of their columns; with
//   `csv_table` (rank_csv_tables(): models, summary, parameter_spread, noise_floor) the rows of that
//   section alone with its own columns. Both after the breakdown's `parameter` and `value` (empty
//   for the overall benchmark); round-trip numbers;
// * json: {score, n_runs, n_points, n_seeds, n_blocks, noise_floor, friedman_chi2, friedman_p,
//   iman_davenport_f, iman_davenport_p, nemenyi_cd, too_few_points, verdict, groups, models,
//   parameter_spread, noise_floor_blocks, by_parameter: [{parameter, value, ...same keys}]}; per model
//   mean_rank, mean_rank_ci [lo, hi], win_rate, win_rate_ci, cross_seed_error,
//   error_over_noise_floor, in_sample_rmse, mean_delta_aicc, failures, blocks, group (0 = best).
void print_benchmark(const jobs::BenchmarkReport& report, Format format, std::ostream& out,
                     const std::string& csv_table = "");

// The csv tables of print_benchmark, in order.
std::vector<std::string> rank_csv_tables();

// "weibull, two_stage and ferrara_preti are not distinguishable here (p = 0.31)" per group.
std::vector<std::string> group_sentences(const jobs::Benchmark& b);

// Cell of a double as text with 4 significant digits (tables for people); NaN/inf -> empty.
Cell rounded_cell(double v);

// Cell of a double; NaN/inf -> empty (NULL).
Cell number_cell(double v);

}  // namespace sievebench::cli
