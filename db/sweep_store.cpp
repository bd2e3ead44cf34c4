#include "db/sweep_store.h"

#include <stdexcept>
#include <string>
#include <unordered_set>

#include "db/settle_store.h"

namespace sievebench::db {
namespace {

constexpr std::string_view kSweepColumns =
    "id, name, spec_json, spec_sha, priority, max_attempts, time_limit_s, fit_models_json, created_at";

SweepRow read_sweep(Statement& s) {
  SweepRow r;
  r.id = SweepId{s.column_int64(0)};
  r.name = s.column_text(1);
  r.spec_json = s.column_text(2);
  r.spec_sha = s.column_text(3);
  r.priority = s.column_int(4);
  r.max_attempts = s.column_int(5);
  r.time_limit_s = s.column_optional_double(6);
  r.fit_models_json = s.column_text(7);
  r.created_at = s.column_double(8);
  return r;
}

void validate(const SweepSpec& sweep, const std::vector<NewJob>& jobs, const std::vector<NewSettle>& settles) {
  std::unordered_set<std::string_view> groups;
  for (const NewSettle& s : settles) {
    if (s.group_hash.empty()) throw std::invalid_argument("settle: group_hash must not be empty");
    groups.insert(s.group_hash);
  }
  if (sweep.name.empty()) throw std::invalid_argument("/name: sweep name must not be empty");
  if (sweep.max_attempts < 1) throw std::invalid_argument("/max_attempts: must be >= 1");
  std::unordered_set<std::string_view> keys;
  keys.reserve(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (jobs[i].case_key.empty()) {
      throw std::invalid_argument("job " + std::to_string(i) + ": case_key must not be empty");
    }
    if (!jobs[i].settle_group.empty() && groups.count(jobs[i].settle_group) == 0) {
      throw std::invalid_argument("job " + std::to_string(i) + ": settle group " + jobs[i].settle_group +
                                  " is not among the sweep's settles");
    }
    if (!keys.insert(jobs[i].case_key).second) {
      throw std::invalid_argument("job " + std::to_string(i) + ": duplicate case_key " + jobs[i].case_key);
    }
  }
}

}  // namespace

SubmitResult insert_sweep(Connection& c, const SweepSpec& sweep, const std::vector<NewJob>& jobs, double now,
                          const std::optional<SweepUpdate>& update, const std::vector<NewSettle>& settles) {
  validate(sweep, jobs, settles);
  ImmediateTransaction tx(c);
  SubmitResult res;
  {
    auto ins = c.cached(
        "INSERT INTO sweeps (name, spec_json, spec_sha, priority, max_attempts, time_limit_s, fit_models_json,"
        " created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) ON CONFLICT(name) DO NOTHING RETURNING id");
    ins->bind_all(sweep.name, sweep.spec_json, sweep.spec_sha, sweep.priority, sweep.max_attempts,
                  sweep.time_limit_s, sweep.fit_models_json, now);
    if (ins->step()) {
      res.sweep_id = SweepId{ins->column_int64(0)};
      res.sweep_created = true;
      ins->run();
    }
  }
  if (res.sweep_created && update) {
    throw SweepConflictError("sweep '" + sweep.name + "' was deleted since it was compared; submit again");
  }
  int priority = sweep.priority, max_attempts = sweep.max_attempts;
  std::optional<double> time_limit_s = sweep.time_limit_s;
  if (!res.sweep_created) {
    auto sel = c.cached("SELECT id, priority, max_attempts, time_limit_s, spec_sha FROM sweeps WHERE name = ?1");
    sel->bind(1, sweep.name);
    if (!sel->step()) throw DbError(1, "sweep '" + sweep.name + "' vanished during insert");
    res.sweep_id = SweepId{sel->column_int64(0)};
    priority = sel->column_int(1);
    max_attempts = sel->column_int(2);
    time_limit_s = sel->column_optional_double(3);
    const std::string stored_sha = sel->column_text(4);
    sel->reset();
    const std::string& expected = update ? update->expected_spec_sha : sweep.spec_sha;
    if (stored_sha != expected) {
      throw SweepConflictError(update ? "sweep '" + sweep.name + "' changed since it was compared; submit again"
                                      : "sweep '" + sweep.name + "' exists with a different spec");
    }
    if (update && update->replace_spec) {
      auto upd = c.cached("UPDATE sweeps SET spec_json = ?2, spec_sha = ?3 WHERE id = ?1");
      upd->bind_all(res.sweep_id.value, sweep.spec_json, sweep.spec_sha);
      upd->run();
    }
  }
  upsert_settles_in_transaction(c, settles, max_attempts, time_limit_s, now);
  auto job = c.cached(
      "INSERT INTO jobs (sweep_id, case_key, params_json, axes_json, seed, priority, max_attempts, time_limit_s,"
      " created_at, settle_id) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)"
      " ON CONFLICT(sweep_id, case_key) DO NOTHING");
  for (const NewJob& j : jobs) {
    std::optional<std::int64_t> settle_id;
    if (!j.settle_group.empty()) {
      const std::optional<SettleId> id = settle_id_in_transaction(c, j.settle_group);
      if (!id) throw DbError(1, "settle group " + j.settle_group + " vanished during insert");
      settle_id = id->value;
    }
    job->reset();
    job->bind_all(res.sweep_id.value, j.case_key, j.params_json, j.axes_json, j.seed, j.priority.value_or(priority),
                  max_attempts, time_limit_s, now, settle_id);
    job->run();
    if (c.changes() == 1) {
      ++res.n_new;
    } else {
      ++res.n_existing;
    }
  }
  tx.commit();
  return res;
}

std::optional<SweepRow> find_sweep(Connection& c, std::string_view name) {
  auto s = c.cached("SELECT " + std::string(kSweepColumns) + " FROM sweeps WHERE name = ?1");
  s->bind(1, name);
  if (!s->step()) return std::nullopt;
  return read_sweep(*s);
}

std::optional<SweepRow> get_sweep(Connection& c, SweepId id) {
  auto s = c.cached("SELECT " + std::string(kSweepColumns) + " FROM sweeps WHERE id = ?1");
  s->bind(1, id.value);
  if (!s->step()) return std::nullopt;
  return read_sweep(*s);
}

std::vector<SweepRow> list_sweeps(Connection& c) {
  auto s = c.cached("SELECT " + std::string(kSweepColumns) + " FROM sweeps ORDER BY id");
  std::vector<SweepRow> out;
  while (s->step()) out.push_back(read_sweep(*s));
  return out;
}

}  // namespace sievebench::db
