#include "jobs/execution/service.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "db/fit_store.h"
#include "db/job_listing.h"
#include "db/job_queue.h"
#include "db/migrations.h"
#include "db/ownership.h"
#include "db/report_queries.h"
#include "db/result_store.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "jobs/io/clock.h"

namespace sievebench::jobs {

struct Service::Impl {
  db::Connection c;
  std::string path;
  SystemClock clock;
};

Service::Service(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Service::Service(Service&&) noexcept = default;
Service& Service::operator=(Service&&) noexcept = default;
Service::~Service() = default;

Service Service::open(const std::string& db_path, DbAccess access) {
  if (access != DbAccess::create && !std::filesystem::exists(db_path)) {
    throw std::runtime_error("no database at " + db_path + " (create it with `sievebench init --db " + db_path +
                             "` or `sievebench submit`)");
  }
  db::Connection c =
      db::Connection::open(db_path, access == DbAccess::read_only ? db::OpenMode::read_only : db::OpenMode::read_write);
  if (access == DbAccess::read_only) {
    db::require_ours_read_only(c);
  } else {
    db::migrate(c);  // Connection::open has refused a foreign or damaged file before any write
  }
  return Service(std::make_unique<Impl>(Impl{std::move(c), db_path, {}}));
}

DatabaseCheck Service::check(const std::string& db_path) {
  if (!std::filesystem::exists(db_path)) throw std::runtime_error("no database at " + db_path);
  DatabaseCheck out;
  int version = db::latest_schema_version();
  try {
    db::Connection c = db::Connection::open(db_path, db::OpenMode::read_only);
    db::require_ours_read_only(c);
    version = db::schema_version(c);
    out.integrity = db::integrity_problems(c, /*quick=*/false);
    out.foreign_keys = db::foreign_key_problems(c);
  } catch (const db::DatabaseDamaged& e) {
    out.unreadable = e.what();  // its message says how to recover
    return out;
  } catch (const db::DbError& e) {
    if (e.primary_code() != 11 && e.primary_code() != 26) throw;  // SQLITE_CORRUPT, SQLITE_NOTADB
    out.unreadable = e.what();
  }
  if (!out.ok()) out.advice = db::recovery_advice(db_path, version);
  return out;
}

const std::string& Service::path() const { return impl_->path; }
int Service::schema_version() { return db::schema_version(impl_->c); }

db::SweepRow Service::resolve_sweep(std::string_view name_or_id) {
  if (auto s = db::find_sweep(impl_->c, name_or_id)) return *s;
  if (!name_or_id.empty() && std::all_of(name_or_id.begin(), name_or_id.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
    if (auto s = db::get_sweep(impl_->c, db::SweepId{std::stoll(std::string(name_or_id))})) return *s;
  }
  std::string known;
  for (const auto& s : db::list_sweeps(impl_->c)) known += (known.empty() ? "" : ", ") + s.name;
  throw std::runtime_error("no sweep '" + std::string(name_or_id) + "' in " + impl_->path +
                           (known.empty() ? std::string(" (no sweeps)") : " (sweeps: " + known + ")"));
}

std::vector<db::SweepRow> Service::sweeps() { return db::list_sweeps(impl_->c); }
db::StateCounts Service::counts(std::optional<db::SweepId> sweep) { return db::counts_by_state(impl_->c, sweep); }
std::int64_t Service::fits_pending(std::optional<db::SweepId> sweep) { return db::count_fits_pending(impl_->c, sweep); }
std::int64_t Service::finished_by(const std::vector<std::string>& worker_ids, double since_s) {
  return db::count_finished_by(impl_->c, worker_ids, since_s);
}
std::vector<db::RunningJob> Service::running(std::optional<db::SweepId> sweep) {
  return db::list_running(impl_->c, sweep);
}
std::vector<db::FailedJob> Service::failed(std::optional<db::SweepId> sweep) { return db::list_failed(impl_->c, sweep); }
std::optional<db::JobDetail> Service::job(db::JobId id) { return db::job_detail(impl_->c, id); }
std::vector<db::JobListRow> Service::jobs(const db::JobListFilter& filter) { return db::list_jobs(impl_->c, filter); }

std::int64_t Service::requeue(const db::RequeueFilter& filter) {
  return db::requeue(impl_->c, filter, impl_->clock.now_s());
}
std::int64_t Service::cancel(const db::CancelFilter& filter) {
  return db::cancel(impl_->c, filter, impl_->clock.now_s());
}

db::QueryResult Service::query(std::string_view sql, std::size_t max_rows) {
  return db::query_read_only(impl_->c, sql, max_rows);
}

bool Service::query(std::string_view sql, std::size_t max_rows, std::optional<double> timeout_s,
                    const std::function<void(const std::vector<std::string>&)>& on_columns,
                    const std::function<void(const std::vector<db::Value>&)>& on_row) {
  db::QueryLimits limits;
  limits.max_rows = max_rows;
  limits.timeout_s = timeout_s;
  return db::query_read_only(impl_->c, sql, limits, on_columns, on_row);
}

void Service::for_each_residual_row(std::optional<db::SweepId> sweep,
                                    const std::function<void(const db::ResidualExportRow&)>& row) {
  db::for_each_residual_row(impl_->c, sweep, row);
}

}  // namespace sievebench::jobs
