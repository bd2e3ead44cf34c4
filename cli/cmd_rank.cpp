// `sievebench rank [--db] [--sweep S] [--by PARAM] [--scope all|undersize|classes|intervals]
//  [--score cross_seed|aicc] [--resamples N] [--format]`: the replicate-aware model benchmark
// (jobs::benchmark): per (point, curve) block the models ranked by their cross-seed predictive error,
// mean rank and win rate with cluster-bootstrap intervals over points, the Friedman test, the groups
// of models that cannot be told apart, the parameter spread over seeds and the noise floor; then the
// same per value of each swept parameter (or of PARAM only).
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/table.h"
#include "jobs/analysis/ranking.h"

namespace sievebench::cli {

Action setup_rank(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep;
    jobs::BenchmarkOptions benchmark;
    Format format = Format::table;
    std::string table;  // empty: every section in one table
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_option("--sweep", o->sweep, "sweep name or id (default: every sweep)");
  app.add_option("--by", o->benchmark.by,
                 "break down by this swept parameter only: axis JSON Pointer or its last token (default: every axis)");
  add_choice_option<jobs::RankScope>(
      app, "--scope", o->benchmark.scope,
      {{"all", jobs::RankScope::all},
       {"undersize", jobs::RankScope::undersize},
       {"classes", jobs::RankScope::classes},
       {"intervals", jobs::RankScope::intervals}},
      "curves compared: all (each class and the whole undersize), undersize, classes, intervals (each sieve "
      "interval of /output/sieve_intervals_m, labelled CLASS[LOWER-UPPER mm])",
      "all");
  add_choice_option<jobs::BenchmarkScore>(
      app, "--score", o->benchmark.score,
      {{"cross_seed", jobs::BenchmarkScore::cross_seed}, {"aicc", jobs::BenchmarkScore::aicc}},
      "what ranks the models in a block: cross_seed (fit one seed, predict the others) or aicc "
      "(in-sample delta AICc; joint and windowed fits left out)",
      "cross_seed");
  app.add_option("--resamples", o->benchmark.n_resamples, "cluster-bootstrap resamples over points")
      ->check(CLI::Range(1000, 1000000))
      ->capture_default_str();
  add_format_option(app, o->format);
  app.add_option("--table", o->table,
                 "with --format csv: write only this section, with its own columns (default: every section in "
                 "one table with a `section` column): models, summary, parameter_spread, noise_floor")
      ->check(CLI::IsMember(rank_csv_tables()));
  return [o]() {
    const jobs::BenchmarkReport r = jobs::benchmark_database(o->db, o->sweep, o->benchmark);
    if (r.overall.n_runs == 0 || r.overall.models.empty()) {
      const bool intervals = o->benchmark.scope == jobs::RankScope::intervals;
      throw std::runtime_error(std::string(intervals ? "no sieve-interval fits" : "no fits") + " to rank in " + o->db +
                               (o->sweep.empty() ? "" : " for sweep " + o->sweep) +
                               (intervals ? " (scenes need /output/sieve_intervals_m; run `sievebench fit` first)"
                                          : " (run `sievebench fit` first)") +
                               (r.overall.verdict.empty() ? std::string() : ": " + r.overall.verdict));
    }
    print_benchmark(r, o->format, std::cout, o->table);
    return kExitOk;
  };
}

}  // namespace sievebench::cli
