// Sweep submission: the sweep row and all its jobs in one BEGIN IMMEDIATE transaction.
//
// Identity: a sweep name pins one spec, identified by spec_sha (jobs/ hashes the resolved spec:
// base scene, axes, seeds, budgets, models). Submitting a name that exists:
//   * with the same spec_sha: only jobs whose case_key is not yet in that sweep are inserted
//     (`ON CONFLICT(sweep_id, case_key) DO NOTHING`); existing jobs are never touched;
//   * with another spec_sha: SweepConflictError, nothing written (never a silent merge), unless the
//     caller passes a SweepUpdate naming the spec_sha it compared against (jobs/ decided that the new
//     jobs belong to the stored sweep, e.g. an explicit append). If the stored spec_sha changed
//     meanwhile (a concurrent submit), SweepConflictError too.
// New jobs of an existing sweep take its stored priority, max_attempts and time limit.
#pragma once

#include <optional>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// A sweep of that name exists with another spec (or it changed since the caller compared).
class SweepConflictError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Adding jobs to an existing sweep whose spec differs from `sweep.spec_sha`.
struct SweepUpdate {
  std::string expected_spec_sha;  // the stored spec_sha the caller compared against
  bool replace_spec = false;      // store sweep.spec_json / spec_sha (the sweep grew its axes or seeds)
};

// Validation (all jobs are checked before anything is written; std::invalid_argument naming the
// job index and field): non-empty name and case keys, max_attempts >= 1, no duplicate case_key
// within `jobs`. JSON validity is enforced by the schema (DbError, transaction rolled back).
// Shared settle: `settles` are the packing groups the jobs name (NewJob::settle_group; every named
// group must be among them), stored in the same transaction (db/settle_store.h
// upsert_settles_in_transaction: a group stored before keeps its row and bed).
SubmitResult insert_sweep(Connection& c, const SweepSpec& sweep, const std::vector<NewJob>& jobs, double now,
                          const std::optional<SweepUpdate>& update = std::nullopt,
                          const std::vector<NewSettle>& settles = {});

std::optional<SweepRow> find_sweep(Connection& c, std::string_view name);
std::optional<SweepRow> get_sweep(Connection& c, SweepId id);
std::vector<SweepRow> list_sweeps(Connection& c);

}  // namespace sievebench::db
