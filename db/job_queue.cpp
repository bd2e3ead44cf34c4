#include "db/job_queue.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "db/result_store.h"
#include "db/settle_store.h"

namespace sievebench::db {
namespace {

// JSON array text of ids / names, bound as one parameter and expanded with json_each in SQL, so each
// statement has a fixed text (prepared once, cached) whatever the list length.
std::string json_array(const std::vector<JobId>& ids) {
  std::string s = "[";
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(ids[i].value);
  }
  return s + "]";
}

std::string json_array(const std::vector<JobState>& states) {
  std::string s = "[";
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (i) s += ',';
    s += '"';
    s.append(to_string(states[i]));
    s += '"';
  }
  return s + "]";
}

std::optional<std::int64_t> opt_id(const std::optional<SweepId>& s) {
  return s ? std::optional<std::int64_t>(s->value) : std::nullopt;
}

std::vector<ReapedJob> reap_in_transaction(Connection& c, double now) {
  // Nothing expired is the common case on every claim: one probe of the jobs_lease index. The
  // UPDATEs below build temporary B-trees (the IN list, the RETURNING buffer) even when they match
  // nothing, which cost more than the rest of a claim.
  {
    auto any = c.cached("SELECT EXISTS (SELECT 1 FROM jobs WHERE state = 'running' AND leased_until < ?1)");
    any->bind(1, now);
    if (!any->step() || any->column_int(0) == 0) return {};
  }
  {
    auto close = c.cached(
        "UPDATE attempts SET outcome = 'failed', failure_class = 'lease_expired', ended_at = ?1,"
        " message = 'lease expired at ' || (SELECT leased_until FROM jobs WHERE id = attempts.job_id)"
        " WHERE outcome = 'running' AND (job_id, n) IN"
        " (SELECT id, attempt FROM jobs WHERE state = 'running' AND leased_until < ?1)");
    close->bind(1, now);
    close->run();
  }
  auto upd = c.cached(
      "UPDATE jobs SET"
      " state = CASE WHEN attempt >= max_attempts THEN 'failed' ELSE 'queued' END,"
      " failure_class = 'lease_expired',"
      " last_error = 'lease expired (worker ' || leased_by || ', attempt ' || attempt || ')',"
      " finished_at = CASE WHEN attempt >= max_attempts THEN ?1 END,"
      " leased_by = NULL, leased_until = NULL, run_after = ?1"
      " WHERE state = 'running' AND leased_until < ?1"
      " RETURNING id, attempt, state");
  upd->bind(1, now);
  std::vector<ReapedJob> out;
  while (upd->step()) {
    out.push_back({JobId{upd->column_int64(0)}, upd->column_int(1),
                   parse_job_state(upd->column_text(2)).value_or(JobState::failed)});
  }
  return out;
}

}  // namespace

std::vector<ReapedJob> reap_expired(Connection& c, double now) {
  ImmediateTransaction tx(c);
  auto out = reap_in_transaction(c, now);
  tx.commit();
  return out;
}

namespace {

// The job claim inside the caller's transaction (after the reap). `with_beds`: also jobs whose shared
// settle is done (their bed is loaded into ClaimedJob::bed); otherwise only jobs that settle
// themselves. Jobs whose settle is not done are never claimed.
std::optional<ClaimedJob> claim_job_in_transaction(Connection& c, const WorkerInfo& worker, double lease_s, double now,
                                                   bool with_beds) {
  std::optional<ClaimedJob> job;
  std::optional<std::int64_t> settle_id;
  {
    // One statement per variant (prepared once, cached). The shared-settle condition is a primary-key
    // probe of settles per candidate row.
    auto claim = c.cached(
        with_beds
            ? "UPDATE jobs SET state = 'running', attempt = attempt + 1, leased_by = ?1, leased_until = ?2 + ?3,"
              " heartbeat_at = ?2, progress = 0"
              " WHERE id = (SELECT id FROM jobs WHERE state = 'queued' AND run_after <= ?2"
              "             AND (settle_id IS NULL OR"
              "                  (SELECT s.state FROM settles s WHERE s.id = jobs.settle_id) = 'done')"
              "             ORDER BY priority DESC, id LIMIT 1)"
              " RETURNING id, sweep_id, attempt, max_attempts, case_key, params_json, axes_json, seed,"
              " time_limit_s, leased_until, settle_id"
            : "UPDATE jobs SET state = 'running', attempt = attempt + 1, leased_by = ?1, leased_until = ?2 + ?3,"
              " heartbeat_at = ?2, progress = 0"
              " WHERE id = (SELECT id FROM jobs WHERE state = 'queued' AND run_after <= ?2 AND settle_id IS NULL"
              "             ORDER BY priority DESC, id LIMIT 1)"
              " RETURNING id, sweep_id, attempt, max_attempts, case_key, params_json, axes_json, seed,"
              " time_limit_s, leased_until, settle_id");
    claim->bind_all(worker.worker_id, now, lease_s);
    if (claim->step()) {
      ClaimedJob j;
      j.id = JobId{claim->column_int64(0)};
      j.sweep_id = SweepId{claim->column_int64(1)};
      j.attempt = claim->column_int(2);
      j.max_attempts = claim->column_int(3);
      j.case_key = claim->column_text(4);
      j.params_json = claim->column_text(5);
      j.axes_json = claim->column_text(6);
      j.seed = claim->column_int64(7);
      j.time_limit_s = claim->column_optional_double(8);
      j.leased_until = claim->column_double(9);
      settle_id = claim->column_optional_int64(10);
      job = std::move(j);
      claim->run();
    }
  }
  if (job) {
    {
      auto att = c.cached(
          "INSERT INTO attempts (job_id, n, backend, external_id, worker_id, host, pid, started_at)"
          " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
      att->bind_all(job->id.value, job->attempt, worker.backend, worker.external_id, worker.worker_id, worker.host,
                    worker.pid, now);
      att->run();
    }
    auto fm = c.cached("SELECT fit_models_json FROM sweeps WHERE id = ?1");
    fm->bind(1, job->sweep_id.value);
    if (fm->step()) job->fit_models_json = fm->column_text(0);
    if (settle_id) {
      auto bed = c.cached("SELECT group_hash, bed_text FROM settles WHERE id = ?1 AND state = 'done'");
      bed->bind(1, *settle_id);
      if (!bed->step()) throw DbError(1, "claim: the bed of job " + std::to_string(job->id.value) + " vanished");
      job->bed = ClaimedJob::Bed{bed->column_text(0), bed->column_text(1)};
    }
  }
  return job;
}

void check_claim_arguments(const WorkerInfo& worker, double lease_s) {
  if (worker.worker_id.empty()) throw std::invalid_argument("worker_id must not be empty");
  if (!(lease_s > 0)) throw std::invalid_argument("lease_s must be > 0");
}

}  // namespace

std::optional<ClaimedJob> claim_next(Connection& c, const WorkerInfo& worker, double lease_s, double now) {
  check_claim_arguments(worker, lease_s);
  ImmediateTransaction tx(c);
  reap_in_transaction(c, now);
  std::optional<ClaimedJob> job = claim_job_in_transaction(c, worker, lease_s, now, false);
  tx.commit();
  return job;
}

std::optional<ClaimedWork> claim_work(Connection& c, const WorkerInfo& worker, double lease_s, double now) {
  check_claim_arguments(worker, lease_s);
  ImmediateTransaction tx(c);
  reap_in_transaction(c, now);
  reap_expired_settles_in_transaction(c, now);
  std::optional<ClaimedWork> out;
  if (std::optional<ClaimedSettle> s = claim_settle_in_transaction(c, worker, lease_s, now)) {
    out = std::move(*s);
  } else if (std::optional<ClaimedJob> j = claim_job_in_transaction(c, worker, lease_s, now, true)) {
    out = std::move(*j);
  }
  tx.commit();
  return out;
}

bool heartbeat(Connection& c, JobId job, int attempt, std::string_view worker_id, double lease_s,
               std::optional<double> progress, double now) {
  if (progress) progress = std::clamp(*progress, 0.0, 1.0);
  ImmediateTransaction tx(c);
  auto s = c.cached(
      "UPDATE jobs SET leased_until = ?4 + ?5, heartbeat_at = ?4, progress = coalesce(?6, progress)"
      " WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'");
  s->bind_all(job.value, attempt, worker_id, now, lease_s, progress);
  s->run();
  const bool ok = c.changes() == 1;
  tx.commit();
  return ok;
}

std::optional<RunId> complete(Connection& c, JobId job, int attempt, std::string_view worker_id,
                              const RunRecord& run, double now) {
  validate_run_record(run);
  ImmediateTransaction tx(c);
  // The fitting of the run is leased to this worker for what is left of its job lease.
  std::optional<double> fit_lease_until;
  {
    auto lease = c.cached("SELECT leased_until FROM jobs WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3");
    lease->bind_all(job.value, attempt, worker_id);
    if (lease->step()) fit_lease_until = lease->column_optional_double(0);
  }
  // The fence goes first: inside one transaction the order is invisible to others, and a stale
  // worker then costs no row inserts before the rollback.
  {
    auto fence = c.cached(
        "UPDATE jobs SET state = 'done', finished_at = ?4, leased_by = NULL, leased_until = NULL, progress = 1,"
        " failure_class = NULL, last_error = NULL"
        " WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'");
    fence->bind_all(job.value, attempt, worker_id, now);
    fence->run();
    if (c.changes() != 1) return std::nullopt;  // tx destructor rolls back
  }
  {
    auto att = c.cached("UPDATE attempts SET outcome = 'done', ended_at = ?3 WHERE job_id = ?1 AND n = ?2");
    att->bind_all(job.value, attempt, now);
    att->run();
  }
  const RunId id = insert_run_rows(c, job, attempt, run, now);
  {
    auto pending = c.cached("UPDATE runs SET fits_pending = 1, fit_leased_by = ?2, fit_leased_until = ?3 WHERE id = ?1");
    pending->bind_all(id.value, worker_id, fit_lease_until);
    pending->run();
  }
  tx.commit();
  return id;
}

std::optional<JobState> fail(Connection& c, JobId job, int attempt, std::string_view worker_id,
                             const FailureReport& report, double now) {
  ImmediateTransaction tx(c);
  std::optional<JobState> state;
  {
    auto s = c.cached(
        "UPDATE jobs SET"
        " state = CASE WHEN ?5 AND attempt < max_attempts THEN 'queued' ELSE 'failed' END,"
        " finished_at = CASE WHEN ?5 AND attempt < max_attempts THEN NULL ELSE ?4 END,"
        " run_after = CASE WHEN ?5 AND attempt < max_attempts THEN ?4 + ?6 ELSE run_after END,"
        " failure_class = ?7, last_error = ?8, leased_by = NULL, leased_until = NULL"
        " WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'"
        " RETURNING state");
    s->bind_all(job.value, attempt, worker_id, now, report.retryable, report.retry_delay_s,
                to_string(report.failure_class), report.message);
    if (!s->step()) return std::nullopt;
    state = parse_job_state(s->column_text(0));
    s->run();
  }
  auto att = c.cached(
      "UPDATE attempts SET outcome = 'failed', ended_at = ?3, failure_class = ?4, message = ?5, exit_code = ?6,"
      " signal = ?7 WHERE job_id = ?1 AND n = ?2");
  att->bind_all(job.value, attempt, now, to_string(report.failure_class), report.message, report.exit_code,
                report.signal);
  att->run();
  tx.commit();
  return state;
}

bool release(Connection& c, JobId job, int attempt, std::string_view worker_id, double now) {
  ImmediateTransaction tx(c);
  {
    auto s = c.cached(
        "UPDATE jobs SET state = 'queued', max_attempts = max_attempts + 1, leased_by = NULL,"
        " leased_until = NULL, run_after = ?4, progress = NULL"
        " WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'");
    s->bind_all(job.value, attempt, worker_id, now);
    s->run();
    if (c.changes() != 1) return false;
  }
  auto att = c.cached(
      "UPDATE attempts SET outcome = 'released', ended_at = ?3, message = 'released by worker'"
      " WHERE job_id = ?1 AND n = ?2");
  att->bind_all(job.value, attempt, now);
  att->run();
  tx.commit();
  return true;
}

std::int64_t requeue(Connection& c, const RequeueFilter& f, double now) {
  for (JobState s : f.states) {
    if (s != JobState::failed && s != JobState::cancelled && s != JobState::done) {
      throw std::invalid_argument("requeue: state '" + std::string(to_string(s)) +
                                  "' cannot be requeued (only failed, cancelled, done)");
    }
  }
  if (f.attempts_budget && *f.attempts_budget < 1) throw std::invalid_argument("requeue: attempts_budget must be >= 1");
  if (f.states.empty()) return 0;
  ImmediateTransaction tx(c);
  auto s = c.cached(
      "UPDATE jobs SET state = 'queued',"
      " max_attempts = attempt + coalesce(?5, (SELECT max_attempts FROM sweeps WHERE id = jobs.sweep_id)),"
      " failure_class = NULL, last_error = NULL, finished_at = NULL, progress = NULL, run_after = ?6"
      " WHERE state IN (SELECT value FROM json_each(?1))"
      " AND (?2 IS NULL OR sweep_id = ?2)"
      " AND (?3 IS NULL OR failure_class = ?3)"
      " AND (?4 IS NULL OR id IN (SELECT value FROM json_each(?4)))");
  std::optional<std::string> cls;
  if (f.failure_class) cls = std::string(to_string(*f.failure_class));
  std::optional<std::string> ids;
  if (!f.ids.empty()) ids = json_array(f.ids);
  s->bind_all(json_array(f.states), opt_id(f.sweep), cls, ids, f.attempts_budget, now);
  s->run();
  const std::int64_t n = c.changes();
  if (n > 0) {
    // A requeued job whose shared settle failed: the settle is queued again with the same budget, so
    // that no queued job waits on a bed that will never exist (db/settle_store.h).
    auto settles = c.cached(
        "UPDATE settles SET state = 'queued', failure_class = NULL, last_error = NULL, finished_at = NULL,"
        " run_after = ?2, max_attempts = attempt + coalesce(?1, (SELECT max(sw.max_attempts) FROM jobs j"
        " JOIN sweeps sw ON sw.id = j.sweep_id WHERE j.settle_id = settles.id))"
        " WHERE state = 'failed' AND EXISTS (SELECT 1 FROM jobs j WHERE j.settle_id = settles.id AND j.state = 'queued')");
    settles->bind_all(f.attempts_budget, now);
    settles->run();
  }
  tx.commit();
  return n;
}

std::int64_t cancel(Connection& c, const CancelFilter& f, double now) {
  if (!f.sweep && f.ids.empty()) throw std::invalid_argument("cancel: give a sweep or job ids");
  std::optional<std::string> ids;
  if (!f.ids.empty()) ids = json_array(f.ids);
  ImmediateTransaction tx(c);
  {
    auto att = c.cached(
        "UPDATE attempts SET outcome = 'cancelled', failure_class = 'cancelled', ended_at = ?3,"
        " message = 'cancelled while running'"
        " WHERE outcome = 'running' AND (job_id, n) IN (SELECT id, attempt FROM jobs WHERE state = 'running'"
        "  AND (?1 IS NULL OR sweep_id = ?1) AND (?2 IS NULL OR id IN (SELECT value FROM json_each(?2))))");
    att->bind_all(opt_id(f.sweep), ids, now);
    att->run();
  }
  auto s = c.cached(
      "UPDATE jobs SET state = 'cancelled', failure_class = 'cancelled', last_error = 'cancelled',"
      " finished_at = ?3, leased_by = NULL, leased_until = NULL"
      " WHERE state IN ('queued', 'running')"
      " AND (?1 IS NULL OR sweep_id = ?1) AND (?2 IS NULL OR id IN (SELECT value FROM json_each(?2)))");
  s->bind_all(opt_id(f.sweep), ids, now);
  s->run();
  const std::int64_t n = c.changes();
  tx.commit();
  return n;
}

StateCounts counts_by_state(Connection& c, std::optional<SweepId> sweep) {
  auto s = c.cached("SELECT state, count(*) FROM jobs WHERE (?1 IS NULL OR sweep_id = ?1) GROUP BY state");
  s->bind(1, opt_id(sweep));
  StateCounts out;
  while (s->step()) {
    const auto st = parse_job_state(s->column_text(0));
    const std::int64_t n = s->column_int64(1);
    if (!st) continue;
    switch (*st) {
      case JobState::queued: out.queued = n; break;
      case JobState::running: out.running = n; break;
      case JobState::done: out.done = n; break;
      case JobState::failed: out.failed = n; break;
      case JobState::cancelled: out.cancelled = n; break;
    }
  }
  return out;
}

std::vector<RunningJob> list_running(Connection& c, std::optional<SweepId> sweep) {
  auto s = c.cached(
      "SELECT j.id, j.sweep_id, sw.name, j.case_key, j.leased_by, j.attempt, j.leased_until, j.heartbeat_at,"
      " j.progress, a.started_at, a.host"
      " FROM jobs j JOIN sweeps sw ON sw.id = j.sweep_id"
      " LEFT JOIN attempts a ON a.job_id = j.id AND a.n = j.attempt"
      " WHERE j.state = 'running' AND (?1 IS NULL OR j.sweep_id = ?1) ORDER BY j.id");
  s->bind(1, opt_id(sweep));
  std::vector<RunningJob> out;
  while (s->step()) {
    RunningJob r;
    r.id = JobId{s->column_int64(0)};
    r.sweep_id = SweepId{s->column_int64(1)};
    r.sweep_name = s->column_text(2);
    r.case_key = s->column_text(3);
    r.leased_by = s->column_text(4);
    r.attempt = s->column_int(5);
    r.leased_until = s->column_double(6);
    r.heartbeat_at = s->column_optional_double(7);
    r.progress = s->column_optional_double(8);
    r.started_at = s->column_optional_double(9);
    r.host = s->column_optional_text(10);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<FailedJob> list_failed(Connection& c, std::optional<SweepId> sweep) {
  auto s = c.cached(
      "SELECT j.id, j.sweep_id, sw.name, j.case_key, j.axes_json, j.attempt, j.max_attempts, j.failure_class,"
      " j.last_error, j.finished_at FROM jobs j JOIN sweeps sw ON sw.id = j.sweep_id"
      " WHERE j.state = 'failed' AND (?1 IS NULL OR j.sweep_id = ?1) ORDER BY j.id");
  s->bind(1, opt_id(sweep));
  std::vector<FailedJob> out;
  while (s->step()) {
    FailedJob r;
    r.id = JobId{s->column_int64(0)};
    r.sweep_id = SweepId{s->column_int64(1)};
    r.sweep_name = s->column_text(2);
    r.case_key = s->column_text(3);
    r.axes_json = s->column_text(4);
    r.attempt = s->column_int(5);
    r.max_attempts = s->column_int(6);
    r.failure_class = s->column_optional_text(7);
    r.last_error = s->column_optional_text(8);
    r.finished_at = s->column_optional_double(9);
    out.push_back(std::move(r));
  }
  return out;
}

std::optional<JobDetail> job_detail(Connection& c, JobId job) {
  JobDetail d;
  {
    auto s = c.cached(
        "SELECT j.id, j.sweep_id, sw.name, j.case_key, j.params_json, j.axes_json, j.seed, j.priority, j.state,"
        " j.attempt, j.max_attempts, j.time_limit_s, j.run_after, j.leased_by, j.leased_until, j.heartbeat_at,"
        " j.progress, j.last_error, j.failure_class, j.created_at, j.finished_at"
        " FROM jobs j JOIN sweeps sw ON sw.id = j.sweep_id WHERE j.id = ?1");
    s->bind(1, job.value);
    if (!s->step()) return std::nullopt;
    JobRow& r = d.job;
    r.id = JobId{s->column_int64(0)};
    r.sweep_id = SweepId{s->column_int64(1)};
    r.sweep_name = s->column_text(2);
    r.case_key = s->column_text(3);
    r.params_json = s->column_text(4);
    r.axes_json = s->column_text(5);
    r.seed = s->column_int64(6);
    r.priority = s->column_int(7);
    r.state = parse_job_state(s->column_text(8)).value_or(JobState::queued);
    r.attempt = s->column_int(9);
    r.max_attempts = s->column_int(10);
    r.time_limit_s = s->column_optional_double(11);
    r.run_after = s->column_double(12);
    r.leased_by = s->column_optional_text(13);
    r.leased_until = s->column_optional_double(14);
    r.heartbeat_at = s->column_optional_double(15);
    r.progress = s->column_optional_double(16);
    r.last_error = s->column_optional_text(17);
    r.failure_class = s->column_optional_text(18);
    r.created_at = s->column_double(19);
    r.finished_at = s->column_optional_double(20);
  }
  {
    auto s = c.cached(
        "SELECT job_id, n, backend, external_id, worker_id, host, pid, started_at, ended_at, outcome,"
        " failure_class, message, exit_code, signal FROM attempts WHERE job_id = ?1 ORDER BY n");
    s->bind(1, job.value);
    while (s->step()) {
      AttemptRow a;
      a.job_id = JobId{s->column_int64(0)};
      a.n = s->column_int(1);
      a.backend = s->column_text(2);
      a.external_id = s->column_optional_text(3);
      a.worker_id = s->column_text(4);
      a.host = s->column_optional_text(5);
      a.pid = s->column_optional_int64(6);
      a.started_at = s->column_double(7);
      a.ended_at = s->column_optional_double(8);
      a.outcome = parse_attempt_outcome(s->column_text(9)).value_or(AttemptOutcome::failed);
      a.failure_class = s->column_optional_text(10);
      a.message = s->column_optional_text(11);
      if (!s->is_null(12)) a.exit_code = s->column_int(12);
      if (!s->is_null(13)) a.signal = s->column_int(13);
      d.attempts.push_back(std::move(a));
    }
  }
  {
    auto s = c.cached(
        "SELECT r.id, r.attempt, r.stop_reason, r.git_hash, r.wall_time_s, r.n_steps,"
        " (SELECT count(*) FROM fits f WHERE f.run_id = r.id), json_extract(r.diagnostics_json, '$.resolution')"
        " FROM runs r WHERE r.job_id = ?1");
    s->bind(1, job.value);
    if (s->step()) {
      RunSummary r;
      r.id = RunId{s->column_int64(0)};
      r.attempt = s->column_int(1);
      r.stop_reason = s->column_text(2);
      r.git_hash = s->column_text(3);
      r.wall_time_s = s->column_double(4);
      r.n_steps = s->column_int64(5);
      r.n_fits = s->column_int64(6);
      if (!s->is_null(7)) r.resolution_json = s->column_text(7);
      d.run = r;
    }
  }
  return d;
}

}  // namespace sievebench::db
