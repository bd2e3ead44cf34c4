// Fit rows: one per (run, scope, model); refitting replaces the row (upsert), keeping its id.
#pragma once

#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// Inserts or replaces the fit of (run_id, scope, model) in one IMMEDIATE transaction; returns its
// id. DbError if the run does not exist or the JSON fields are not valid JSON.
FitId upsert_fit(Connection& c, const FitRecord& fit);

// Fits matching the filter (empty filter: all), ordered by run, scope, model.
std::vector<FitRecord> list_fits(Connection& c, const FitFilter& filter = {});

}  // namespace sievebench::db
