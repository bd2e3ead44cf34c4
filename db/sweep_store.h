// Sweep submission: the sweep row and all its jobs in one BEGIN IMMEDIATE transaction.
//
// Identity: a sweep is identified by its name. Submitting a name that exists leaves the sweep row
// unchanged (spec, priority, budgets are those of the first submit) and only inserts jobs whose
// case_key is not yet in that sweep (`ON CONFLICT(sweep_id, case_key) DO NOTHING`); existing jobs
// are never touched whatever their state. This holds even if the spec differs: a changed spec
// under the same name adds its new cases to the old sweep. Use a new name for a separate study.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// Validation (all jobs are checked before anything is written; std::invalid_argument naming the
// job index and field): non-empty name and case keys, max_attempts >= 1, no duplicate case_key
// within `jobs`. JSON validity is enforced by the schema (DbError, transaction rolled back).
SubmitResult insert_sweep(Connection& c, const SweepSpec& sweep, const std::vector<NewJob>& jobs, double now);

std::optional<SweepRow> find_sweep(Connection& c, std::string_view name);
std::optional<SweepRow> get_sweep(Connection& c, SweepId id);
std::vector<SweepRow> list_sweeps(Connection& c);

}  // namespace sievebench::db
