// Model ranking over stored fits (fitting.md §5.7): every model against every fitted curve of every
// run of a sweep, overall and broken down by each swept parameter value (the job's axes_json).
//
// One comparison = one (run, scope) with its fits; fitting::rank_within_run ranks the models by AICc
// inside it (failures get the worst rank, never a dropped row). Joint fits (gaudin_trials, stored at
// scope -1 with extra_json.joint) are fitted to other data than the whole-undersize curve, so they are
// counted (runs, failures, medians) but not ranked, like window-limited fits.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "fitting/select.h"

namespace sievebench::db {
class Connection;
}

namespace sievebench::jobs {

enum class RankScope {
  all,        // every class scope and the whole undersize: one comparison each
  undersize,  // scope -1 only (one comparison per run)
  classes,    // size-class scopes only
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

}  // namespace sievebench::jobs
