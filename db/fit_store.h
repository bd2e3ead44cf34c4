// Fit rows: one per (run, scope, model) (and per (run, interval, model) for sieve intervals); refitting
// replaces the row (upsert), keeping its id.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// Inserts or replaces the fit of (run_id, scope, model) in one IMMEDIATE transaction; returns its
// id. DbError if the run does not exist or the JSON fields are not valid JSON.
FitId upsert_fit(Connection& c, const FitRecord& fit);

// Fits matching the filter (empty filter: all), ordered by run, scope, model.
std::vector<FitRecord> list_fits(Connection& c, const FitFilter& filter = {});

// Sieve-interval fits (table interval_fits, migrations.cpp kSieveIntervals): the same record with
// `scope` holding the interval index (sieve_intervals.interval) or kIntervalJoint; one row per
// (run, interval, model), upserted and listed (ordered by run, interval, model) like the class fits.
// list_fits never returns them.
FitId upsert_interval_fit(Connection& c, const FitRecord& fit);
std::vector<FitRecord> list_interval_fits(Connection& c, const FitFilter& filter = {});

// Fitting that a killed worker left undone (migrations.cpp kHardening): runs.fits_pending = 1.
// Claims the oldest pending run whose fit lease is free or expired for `worker_id` until
// now + lease_s (one IMMEDIATE transaction); nullopt when there is none.
struct PendingFit {
  RunId run;
  JobId job;
};
std::optional<PendingFit> claim_pending_fit(Connection& c, std::string_view worker_id, double lease_s, double now);

// The run's fits are written: clears fits_pending and the fit lease.
void clear_fits_pending(Connection& c, RunId run);

// Frees the fit leases of a worker known to be dead (its pending runs can be claimed at once).
// Returns the number of runs freed.
std::int64_t release_fit_leases(Connection& c, std::string_view worker_id);

// Pending runs whose fitting `worker_id` does not hold: another worker is fitting them, or will
// once that worker's fit lease has expired (an idle worker waits for those before it exits).
std::int64_t count_fits_pending_elsewhere(Connection& c, std::string_view worker_id);

// Runs whose fitting is still pending (optionally of one sweep).
std::int64_t count_fits_pending(Connection& c, std::optional<SweepId> sweep = std::nullopt);

}  // namespace sievebench::db
