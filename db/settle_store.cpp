#include "db/settle_store.h"

#include <string>

namespace sievebench::db {
namespace {

constexpr std::size_t kGroupDigits = 12;  // of the hash, in messages

// Fails the queued jobs of settle `id` (inside the caller's transaction).
void fail_dependents(Connection& c, std::int64_t id, std::string_view failure_class, std::string_view message,
                     double now) {
  auto s = c.cached(
      "UPDATE jobs SET state = 'failed', failure_class = ?2, last_error = ?3, finished_at = ?4"
      " WHERE settle_id = ?1 AND state = 'queued'");
  s->bind_all(id, failure_class, message, now);
  s->run();
}

constexpr std::string_view kSettleColumns =
    "s.id, s.group_hash, s.scene_json, s.state, s.attempt, s.max_attempts, s.leased_by, s.failure_class,"
    " s.last_error, s.bed_sha, s.leased_until, s.settle_wall_s, s.settle_cpu_s, s.finished_at, s.settle_steps,"
    " (SELECT count(*) FROM jobs j WHERE j.settle_id = s.id)";

SettleRow read_settle(Statement& s) {
  SettleRow r;
  r.id = SettleId{s.column_int64(0)};
  r.group_hash = s.column_text(1);
  r.scene_json = s.column_text(2);
  r.state = parse_settle_state(s.column_text(3)).value_or(SettleState::failed);
  r.attempt = s.column_int(4);
  r.max_attempts = s.column_int(5);
  r.leased_by = s.column_optional_text(6);
  r.failure_class = s.column_optional_text(7);
  r.last_error = s.column_optional_text(8);
  r.bed_sha = s.column_optional_text(9);
  r.leased_until = s.column_optional_double(10);
  r.settle_wall_s = s.column_optional_double(11);
  r.settle_cpu_s = s.column_optional_double(12);
  r.finished_at = s.column_optional_double(13);
  r.settle_steps = s.column_optional_int64(14);
  r.n_jobs = s.column_int64(15);
  return r;
}

}  // namespace

std::string settle_failure_message(std::string_view group_hash, std::string_view reason) {
  return "shared settle of group " + std::string(group_hash.substr(0, kGroupDigits)) + " failed: " + std::string(reason);
}

void upsert_settles_in_transaction(Connection& c, const std::vector<NewSettle>& settles, int max_attempts,
                                   std::optional<double> time_limit_s, double now) {
  auto s = c.cached(
      "INSERT INTO settles (group_hash, scene_json, max_attempts, time_limit_s, run_after, created_at)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?5) ON CONFLICT(group_hash) DO UPDATE SET state = 'queued',"
      " max_attempts = settles.attempt + excluded.max_attempts, failure_class = NULL, last_error = NULL,"
      " finished_at = NULL, run_after = excluded.run_after WHERE settles.state = 'failed'");
  for (const NewSettle& n : settles) {
    s->reset();
    s->bind_all(n.group_hash, n.scene_json, max_attempts, time_limit_s, now);
    s->run();
  }
}

std::optional<SettleId> settle_id_in_transaction(Connection& c, std::string_view group_hash) {
  auto s = c.cached("SELECT id FROM settles WHERE group_hash = ?1");
  s->bind(1, group_hash);
  if (!s->step()) return std::nullopt;
  return SettleId{s->column_int64(0)};
}

void reap_expired_settles_in_transaction(Connection& c, double now) {
  {
    auto any = c.cached("SELECT EXISTS (SELECT 1 FROM settles WHERE state = 'running' AND leased_until < ?1)");
    any->bind(1, now);
    if (!any->step() || any->column_int(0) == 0) return;
  }
  struct Reaped {
    std::int64_t id;
    std::string group, state, message;
  };
  std::vector<Reaped> reaped;
  {
    auto upd = c.cached(
        "UPDATE settles SET"
        " state = CASE WHEN attempt >= max_attempts THEN 'failed' ELSE 'queued' END,"
        " failure_class = 'lease_expired',"
        " last_error = 'lease expired (worker ' || leased_by || ', attempt ' || attempt || ')',"
        " finished_at = CASE WHEN attempt >= max_attempts THEN ?1 END,"
        " leased_by = NULL, leased_until = NULL, run_after = ?1"
        " WHERE state = 'running' AND leased_until < ?1"
        " RETURNING id, group_hash, state, last_error");
    upd->bind(1, now);
    while (upd->step()) reaped.push_back({upd->column_int64(0), upd->column_text(1), upd->column_text(2), upd->column_text(3)});
  }
  for (const Reaped& r : reaped) {
    if (r.state == "failed") fail_dependents(c, r.id, "lease_expired", settle_failure_message(r.group, r.message), now);
  }
}

std::optional<ClaimedSettle> claim_settle_in_transaction(Connection& c, const WorkerInfo& worker, double lease_s,
                                                         double now) {
  auto claim = c.cached(
      "UPDATE settles SET state = 'running', attempt = attempt + 1, leased_by = ?1, leased_until = ?2 + ?3,"
      " heartbeat_at = ?2"
      " WHERE id = (SELECT s.id FROM settles s WHERE s.state = 'queued' AND s.run_after <= ?2"
      "             AND EXISTS (SELECT 1 FROM jobs j WHERE j.settle_id = s.id AND j.state = 'queued')"
      "             ORDER BY s.id LIMIT 1)"
      " RETURNING id, group_hash, scene_json, attempt, max_attempts, time_limit_s, leased_until");
  claim->bind_all(worker.worker_id, now, lease_s);
  if (!claim->step()) return std::nullopt;
  ClaimedSettle s;
  s.id = SettleId{claim->column_int64(0)};
  s.group_hash = claim->column_text(1);
  s.scene_json = claim->column_text(2);
  s.attempt = claim->column_int(3);
  s.max_attempts = claim->column_int(4);
  s.time_limit_s = claim->column_optional_double(5);
  s.leased_until = claim->column_double(6);
  claim->run();
  return s;
}

bool heartbeat_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id, double lease_s,
                      double now) {
  ImmediateTransaction tx(c);
  auto s = c.cached(
      "UPDATE settles SET leased_until = ?4 + ?5, heartbeat_at = ?4"
      " WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'");
  s->bind_all(id.value, attempt, worker_id, now, lease_s);
  s->run();
  const bool ok = c.changes() == 1;
  tx.commit();
  return ok;
}

bool complete_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id, const SettleBed& bed,
                     double now) {
  ImmediateTransaction tx(c);
  auto s = c.cached(
      "UPDATE settles SET state = 'done', bed_text = ?4, bed_sha = ?5, solver_version = ?6, settle_wall_s = ?7,"
      " settle_cpu_s = ?8, settle_steps = ?9, finished_at = ?10, leased_by = NULL, leased_until = NULL,"
      " failure_class = NULL, last_error = NULL"
      " WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'");
  s->bind_all(id.value, attempt, worker_id, bed.text, bed.sha, bed.solver_version, bed.wall_s, bed.cpu_s, bed.steps,
              now);
  s->run();
  if (c.changes() != 1) return false;
  tx.commit();
  return true;
}

std::optional<SettleState> fail_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id,
                                       const FailureReport& report, double now) {
  ImmediateTransaction tx(c);
  std::optional<SettleState> state;
  std::string group;
  {
    auto s = c.cached(
        "UPDATE settles SET"
        " state = CASE WHEN ?5 AND attempt < max_attempts THEN 'queued' ELSE 'failed' END,"
        " finished_at = CASE WHEN ?5 AND attempt < max_attempts THEN NULL ELSE ?4 END,"
        " run_after = CASE WHEN ?5 AND attempt < max_attempts THEN ?4 + ?6 ELSE run_after END,"
        " failure_class = ?7, last_error = ?8, leased_by = NULL, leased_until = NULL"
        " WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'"
        " RETURNING state, group_hash");
    s->bind_all(id.value, attempt, worker_id, now, report.retryable, report.retry_delay_s,
                to_string(report.failure_class), report.message);
    if (!s->step()) return std::nullopt;
    state = parse_settle_state(s->column_text(0));
    group = s->column_text(1);
    s->run();
  }
  if (state == SettleState::failed) {
    fail_dependents(c, id.value, to_string(report.failure_class), settle_failure_message(group, report.message), now);
  }
  tx.commit();
  return state;
}

bool release_settle(Connection& c, SettleId id, int attempt, std::string_view worker_id, double now) {
  ImmediateTransaction tx(c);
  auto s = c.cached(
      "UPDATE settles SET state = 'queued', max_attempts = max_attempts + 1, leased_by = NULL, leased_until = NULL,"
      " run_after = ?4 WHERE id = ?1 AND attempt = ?2 AND leased_by = ?3 AND state = 'running'");
  s->bind_all(id.value, attempt, worker_id, now);
  s->run();
  if (c.changes() != 1) return false;
  tx.commit();
  return true;
}

std::vector<SettleLease> settles_leased_by(Connection& c, std::string_view worker_id) {
  auto s = c.cached("SELECT id, attempt FROM settles WHERE state = 'running' AND leased_by = ?1 ORDER BY id");
  s->bind(1, worker_id);
  std::vector<SettleLease> out;
  while (s->step()) out.push_back({SettleId{s->column_int64(0)}, s->column_int(1)});
  return out;
}

std::vector<SettleRow> list_settles(Connection& c) {
  auto s = c.cached("SELECT " + std::string(kSettleColumns) + " FROM settles s ORDER BY s.id");
  std::vector<SettleRow> out;
  while (s->step()) out.push_back(read_settle(*s));
  return out;
}

std::optional<SettleRow> find_settle(Connection& c, std::string_view group_hash) {
  auto s = c.cached("SELECT " + std::string(kSettleColumns) + " FROM settles s WHERE s.group_hash = ?1");
  s->bind(1, group_hash);
  if (!s->step()) return std::nullopt;
  return read_settle(*s);
}

std::optional<std::string> settle_bed_text(Connection& c, SettleId id) {
  auto s = c.cached("SELECT bed_text FROM settles WHERE id = ?1 AND state = 'done'");
  s->bind(1, id.value);
  if (!s->step()) return std::nullopt;
  return s->column_text(0);
}

std::int64_t count_shared_settle_jobs(Connection& c, JobState state) {
  auto s = c.cached("SELECT count(*) FROM jobs WHERE settle_id IS NOT NULL AND state = ?1");
  s->bind(1, to_string(state));
  s->step();
  return s->column_int64(0);
}

}  // namespace sievebench::db
