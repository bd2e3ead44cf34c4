// Run results: insertion of a run's rows and the read side (curves, runs missing fits, exports).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// std::invalid_argument if a sample's mass_kg/count do not have one entry per class, a passage's
// size_class is out of range, or there are no classes; with sieve intervals, if an interval's class
// is out of range or its bounds are not 0 <= lower_m < upper_m, a class has no interval, a sample
// lacks one value per interval, or the intervals of a class do not add up to the class (counts
// exactly, masses to 1e-9 relative) at some sample. Called by
// complete() before it writes.
void validate_run_record(const RunRecord& run);

// Inserts runs + size_classes + residual_samples + sieve_intervals + interval_samples + run_energy +
// passage_events for (job, attempt),
// replacing a previous run of that job. Precondition: inside a write transaction of the caller
// (complete() or a file-ingest path) and the attempts row (job, attempt) exists.
RunId insert_run_rows(Connection& c, JobId job, int attempt, const RunRecord& run, double now);

std::optional<RunId> run_for_job(Connection& c, JobId job);

// All classes of a run, each with its samples in time order (empty if the run does not exist).
std::vector<ResidualCurve> load_residual_curves(Connection& c, RunId run);

// All sieve intervals of a run (in interval order), each with its samples in time order; empty if
// the run has none (no /output/sieve_intervals_m, or stored before the kSieveIntervals migration).
std::vector<IntervalCurve> load_interval_curves(Connection& c, RunId run);

// Runs lacking a fit row (any scope) for at least one of the models. With `models` empty, the
// models requested by each run's sweep (sweeps.fit_models_json) are used. Ordered by run id.
std::vector<RunId> runs_missing_fits(Connection& c, std::optional<SweepId> sweep = std::nullopt,
                                     const std::vector<std::string>& models = {});

// Streams every residual sample (optionally of one sweep) ordered by run, class, time.
void for_each_residual_row(Connection& c, std::optional<SweepId> sweep,
                           const std::function<void(const ResidualExportRow&)>& row);

}  // namespace sievebench::db
