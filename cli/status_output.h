// The status report (used by `status` and `demo`).
#pragma once

#include <optional>
#include <ostream>

#include "cli/table.h"
#include "db/records.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {

// Table format: a counts table per sweep, then running and failed jobs (sections left out when
// empty). csv/json: one table with a `section` column (counts, running, failed).
void print_status(jobs::Service& service, std::optional<db::SweepId> sweep, Format format, std::ostream& out);

}  // namespace sievebench::cli
