#include "db/backend_store.h"

namespace sievebench::db {

bool set_external_id(Connection& c, JobId job, int attempt, std::string_view worker_id,
                     std::string_view external_id) {
  ImmediateTransaction tx(c);
  auto s = c.cached(
      "UPDATE attempts SET external_id = ?4 WHERE job_id = ?1 AND n = ?2 AND outcome = 'running'"
      " AND EXISTS (SELECT 1 FROM jobs WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running')");
  s->bind_all(job.value, attempt, worker_id, external_id);
  s->run();
  const bool ok = c.changes() == 1;
  tx.commit();
  return ok;
}

std::int64_t renew_leases(Connection& c, std::string_view worker_id, double lease_s, double now) {
  ImmediateTransaction tx(c);
  auto s = c.cached(
      "UPDATE jobs SET leased_until = ?2 + ?3, heartbeat_at = ?2 WHERE leased_by = ?1 AND state = 'running'");
  s->bind_all(worker_id, now, lease_s);
  s->run();
  const std::int64_t n = c.changes();
  tx.commit();
  return n;
}

std::vector<OpenAttempt> open_attempts(Connection& c, std::string_view backend) {
  auto s = c.cached(
      "SELECT a.job_id, a.n, a.worker_id, a.external_id, a.started_at, j.heartbeat_at FROM attempts a"
      " JOIN jobs j ON j.id = a.job_id AND j.attempt = a.n AND j.state = 'running'"
      " WHERE a.outcome = 'running' AND a.backend = ?1 ORDER BY a.job_id");
  s->bind(1, backend);
  std::vector<OpenAttempt> out;
  while (s->step()) {
    out.push_back({JobId{s->column_int64(0)}, s->column_int(1), s->column_text(2), s->column_optional_text(3),
                   s->column_double(4), s->column_optional_double(5)});
  }
  return out;
}

}  // namespace sievebench::db
