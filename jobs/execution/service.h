// The queue database as the CLI sees it: one object per command invocation, no SQLite types in the
// interface (cli/ may use jobs/ and db/records.h only; docs/architecture.md §2).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/job_listing.h"
#include "db/records.h"

namespace sievebench::jobs {

// Every access refuses a file that is not a sievebench database (db/ownership.h); the writing ones
// also refuse a damaged file (PRAGMA quick_check) before anything is written.
enum class DbAccess {
  create,     // create the file if needed and migrate the schema
  existing,   // the file must exist (std::runtime_error naming it otherwise); migrated if older
  read_only,  // the file must exist; SQLITE_OPEN_READONLY, no schema change, no write of any kind
};

// `sievebench check`: PRAGMA integrity_check and foreign_key_check of a database.
struct DatabaseCheck {
  std::vector<std::string> integrity;    // integrity_check rows other than "ok" (at most 100)
  std::vector<std::string> foreign_keys;  // one line per row whose parent is missing
  std::string unreadable;                 // the error when the file could not be read at all
  std::string advice;                     // how to recover (empty when intact)
  bool ok() const { return integrity.empty() && foreign_keys.empty() && unreadable.empty(); }
};

class Service {
 public:
  static Service open(const std::string& db_path, DbAccess access);
  // Opens read-only and checks everything; never writes. std::runtime_error if the file is missing
  // or not a sievebench database.
  static DatabaseCheck check(const std::string& db_path);
  Service(Service&&) noexcept;
  Service& operator=(Service&&) noexcept;
  ~Service();

  const std::string& path() const;
  int schema_version();

  // A sweep by name, or by numeric id when `name_or_id` is all digits and no sweep has that name.
  // std::runtime_error listing the known sweeps if none matches.
  db::SweepRow resolve_sweep(std::string_view name_or_id);
  std::vector<db::SweepRow> sweeps();

  db::StateCounts counts(std::optional<db::SweepId> sweep = std::nullopt);
  // Done runs whose fitting is still to be completed (db::count_fits_pending).
  std::int64_t fits_pending(std::optional<db::SweepId> sweep = std::nullopt);
  // Jobs finished (done or failed) by these workers since since_s (db::count_finished_by).
  std::int64_t finished_by(const std::vector<std::string>& worker_ids, double since_s);
  std::vector<db::RunningJob> running(std::optional<db::SweepId> sweep = std::nullopt);
  std::vector<db::FailedJob> failed(std::optional<db::SweepId> sweep = std::nullopt);
  std::optional<db::JobDetail> job(db::JobId id);
  std::vector<db::JobListRow> jobs(const db::JobListFilter& filter = {});

  std::int64_t requeue(const db::RequeueFilter& filter);
  std::int64_t cancel(const db::CancelFilter& filter);

  // User SQL; only on a read_only Service (db::query_read_only refuses anything that writes).
  db::QueryResult query(std::string_view sql, std::size_t max_rows);
  // Streaming form (rows passed on as read; time limit); returns true if rows beyond max_rows existed.
  bool query(std::string_view sql, std::size_t max_rows, std::optional<double> timeout_s,
             const std::function<void(const std::vector<std::string>&)>& on_columns,
             const std::function<void(const std::vector<db::Value>&)>& on_row);

  void for_each_residual_row(std::optional<db::SweepId> sweep,
                             const std::function<void(const db::ResidualExportRow&)>& row);

 private:
  struct Impl;
  explicit Service(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sievebench::jobs
