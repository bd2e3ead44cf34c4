#include "db/fit_store.h"

#include <string>

namespace sievebench::db {

namespace {

// Class fits (table fits, key column scope) and sieve-interval fits (table interval_fits, key column
// interval) have the same columns (migrations.cpp kSieveIntervals): one statement text per table.
struct FitTable {
  std::string upsert, list;
};

FitTable fit_table_sql(const std::string& table, const std::string& key) {
  FitTable t;
  t.upsert = "INSERT INTO " + table + " (run_id, " + key +
             ", model, status, message, params_json, std_errors_json, se_method,"
             " extra_json, n_points, sse, rmse, max_abs_err, r2, aicc, bic, t50_rel_err, t90_rel_err, predictive_rmse,"
             " iterations, wall_time_s, fitted_at)"
             " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22)"
             " ON CONFLICT(run_id, " + key +
             ", model) DO UPDATE SET status = excluded.status, message = excluded.message,"
             " params_json = excluded.params_json, std_errors_json = excluded.std_errors_json,"
             " se_method = excluded.se_method, extra_json = excluded.extra_json, n_points = excluded.n_points,"
             " sse = excluded.sse, rmse = excluded.rmse, max_abs_err = excluded.max_abs_err, r2 = excluded.r2,"
             " aicc = excluded.aicc, bic = excluded.bic, t50_rel_err = excluded.t50_rel_err,"
             " t90_rel_err = excluded.t90_rel_err, predictive_rmse = excluded.predictive_rmse,"
             " iterations = excluded.iterations, wall_time_s = excluded.wall_time_s, fitted_at = excluded.fitted_at"
             " RETURNING id";
  t.list = "SELECT f.id, f.run_id, f." + key +
           ", f.model, f.status, f.message, f.params_json, f.std_errors_json,"
           " f.se_method, f.extra_json, f.n_points, f.sse, f.rmse, f.max_abs_err, f.r2, f.aicc, f.bic, f.t50_rel_err,"
           " f.t90_rel_err, f.predictive_rmse, f.iterations, f.wall_time_s, f.fitted_at"
           " FROM " + table + " f JOIN runs r ON r.id = f.run_id JOIN jobs j ON j.id = r.job_id"
           " WHERE (?1 IS NULL OR f.run_id = ?1) AND (?2 IS NULL OR j.sweep_id = ?2) AND (?3 IS NULL OR f.model = ?3)"
           " ORDER BY f.run_id, f." + key + ", f.model";
  return t;
}

const FitTable& class_fits() {
  static const FitTable t = fit_table_sql("fits", "scope");
  return t;
}
const FitTable& interval_fits() {
  static const FitTable t = fit_table_sql("interval_fits", "interval");
  return t;
}

FitId upsert_into(Connection& c, const FitTable& table, const FitRecord& f) {
  ImmediateTransaction tx(c);
  FitId id;
  {
    auto s = c.cached(table.upsert);
    s->bind_all(f.run_id.value, f.scope, f.model, f.status, f.message, f.params_json, f.std_errors_json, f.se_method,
                f.extra_json, f.n_points, f.sse, f.rmse, f.max_abs_err, f.r2, f.aicc, f.bic, f.t50_rel_err,
                f.t90_rel_err, f.predictive_rmse, f.iterations, f.wall_time_s, f.fitted_at);
    s->step();
    id = FitId{s->column_int64(0)};
    s->run();
  }
  tx.commit();
  return id;
}

std::vector<FitRecord> list_from(Connection& c, const FitTable& table, const FitFilter& filter) {
  auto s = c.cached(table.list);
  s->bind(1, filter.run_id ? std::optional<std::int64_t>(filter.run_id->value) : std::nullopt);
  s->bind(2, filter.sweep ? std::optional<std::int64_t>(filter.sweep->value) : std::nullopt);
  s->bind(3, filter.model);
  std::vector<FitRecord> out;
  while (s->step()) {
    FitRecord f;
    f.id = FitId{s->column_int64(0)};
    f.run_id = RunId{s->column_int64(1)};
    f.scope = s->column_int(2);
    f.model = s->column_text(3);
    f.status = s->column_text(4);
    f.message = s->column_text(5);
    f.params_json = s->column_text(6);
    f.std_errors_json = s->column_text(7);
    f.se_method = s->column_text(8);
    f.extra_json = s->column_text(9);
    f.n_points = s->column_int64(10);
    f.sse = s->column_optional_double(11);
    f.rmse = s->column_optional_double(12);
    f.max_abs_err = s->column_optional_double(13);
    f.r2 = s->column_optional_double(14);
    f.aicc = s->column_optional_double(15);
    f.bic = s->column_optional_double(16);
    f.t50_rel_err = s->column_optional_double(17);
    f.t90_rel_err = s->column_optional_double(18);
    f.predictive_rmse = s->column_optional_double(19);
    f.iterations = s->column_int64(20);
    f.wall_time_s = s->column_double(21);
    f.fitted_at = s->column_double(22);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace

FitId upsert_fit(Connection& c, const FitRecord& f) { return upsert_into(c, class_fits(), f); }

std::vector<FitRecord> list_fits(Connection& c, const FitFilter& filter) { return list_from(c, class_fits(), filter); }

FitId upsert_interval_fit(Connection& c, const FitRecord& f) { return upsert_into(c, interval_fits(), f); }

std::vector<FitRecord> list_interval_fits(Connection& c, const FitFilter& filter) {
  return list_from(c, interval_fits(), filter);
}

std::optional<PendingFit> claim_pending_fit(Connection& c, std::string_view worker_id, double lease_s, double now) {
  ImmediateTransaction tx(c);
  std::optional<PendingFit> run;
  {
    auto s = c.cached(
        "UPDATE runs SET fit_leased_by = ?1, fit_leased_until = ?2 + ?3"
        " WHERE id = (SELECT id FROM runs WHERE fits_pending = 1 AND (fit_leased_until IS NULL OR fit_leased_until < ?2)"
        "             ORDER BY id LIMIT 1)"
        " RETURNING id, job_id");
    s->bind_all(worker_id, now, lease_s);
    if (s->step()) run = PendingFit{RunId{s->column_int64(0)}, JobId{s->column_int64(1)}};
    s->run();
  }
  tx.commit();
  return run;
}

void clear_fits_pending(Connection& c, RunId run) {
  auto s = c.cached(
      "UPDATE runs SET fits_pending = 0, fit_leased_by = NULL, fit_leased_until = NULL"
      " WHERE id = ?1 AND fits_pending = 1");
  s->bind(1, run.value);
  s->run();
}

std::int64_t release_fit_leases(Connection& c, std::string_view worker_id) {
  auto s = c.cached(
      "UPDATE runs SET fit_leased_by = NULL, fit_leased_until = NULL WHERE fits_pending = 1 AND fit_leased_by = ?1");
  s->bind(1, worker_id);
  s->run();
  return c.changes();
}

std::int64_t count_fits_pending_elsewhere(Connection& c, std::string_view worker_id) {
  auto s = c.cached(
      "SELECT count(*) FROM runs WHERE fits_pending = 1 AND (fit_leased_by IS NULL OR fit_leased_by <> ?1)");
  s->bind(1, worker_id);
  s->step();
  return s->column_int64(0);
}

std::int64_t count_fits_pending(Connection& c, std::optional<SweepId> sweep) {
  auto s = c.cached(
      "SELECT count(*) FROM runs r JOIN jobs j ON j.id = r.job_id WHERE r.fits_pending = 1"
      " AND (?1 IS NULL OR j.sweep_id = ?1)");
  s->bind(1, sweep ? std::optional<std::int64_t>(sweep->value) : std::nullopt);
  s->step();
  return s->column_int64(0);
}

}  // namespace sievebench::db
