// Queue calls for backends whose executions run elsewhere (Slurm): the service claims the jobs
// itself and holds their leases on behalf of a remote execution, records that execution's id on
// each attempt, and renews all leases of one execution at once.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db {

// Sets attempts.external_id (e.g. Slurm "1234_7") of (job, attempt) if the job is still running
// under worker_id's lease at that attempt (fenced like heartbeat). false if the fence fails.
bool set_external_id(Connection& c, JobId job, int attempt, std::string_view worker_id,
                     std::string_view external_id);

// Renews, in one statement, the lease of every running job leased by worker_id to now + lease_s
// (heartbeat_at = now; progress unchanged). Returns the number of jobs renewed.
std::int64_t renew_leases(Connection& c, std::string_view worker_id, double lease_s, double now);

struct OpenAttempt {
  JobId job;
  int attempt = 0;
  std::string worker_id;
  std::optional<std::string> external_id;
  double started_at = 0.0;
  std::optional<double> heartbeat_at;  // the job's last lease renewal
};

// The open attempts (job running at that attempt, attempts.outcome = 'running') of `backend`,
// with their job's heartbeat_at, ordered by job id.
std::vector<OpenAttempt> open_attempts(Connection& c, std::string_view backend);

}  // namespace sievebench::db
