#include "cli/status_output.h"

#include <algorithm>

#include "jobs/io/clock.h"

namespace sievebench::cli {
namespace {

Cell opt(const std::optional<std::string>& v) { return v ? Cell(*v) : Cell(); }
Cell opt(const std::optional<double>& v) { return v ? Cell(*v) : Cell(); }

}  // namespace

void print_status(jobs::Service& s, std::optional<db::SweepId> sweep, Format format, std::ostream& out) {
  // fits_pending: done runs whose fitting a killed worker left undone (the next worker completes it).
  Table counts{{"sweep", "queued", "running", "done", "failed", "cancelled", "total", "fits_pending"}, {}};
  for (const db::SweepRow& row : s.sweeps()) {
    if (sweep && row.id != *sweep) continue;
    const db::StateCounts n = s.counts(row.id);
    counts.rows.push_back({row.name, n.queued, n.running, n.done, n.failed, n.cancelled, n.total(),
                           s.fits_pending(row.id)});
  }
  Table running{{"job", "sweep", "attempt", "worker", "progress", "heartbeat_age_s", "lease_left_s"}, {}};
  const auto now_rows = s.running(sweep);
  const double now = jobs::SystemClock{}.now_s();
  for (const db::RunningJob& r : now_rows) {
    running.rows.push_back({r.id.value, r.sweep_name, static_cast<std::int64_t>(r.attempt), r.leased_by,
                            opt(r.progress),
                            r.heartbeat_at ? Cell(now - *r.heartbeat_at) : Cell(),
                            r.heartbeat_at ? Cell(r.leased_until - now) : Cell()});
  }
  Table failed{{"job", "sweep", "attempts", "reason", "error", "axes"}, {}};
  for (const db::FailedJob& f : s.failed(sweep)) {
    failed.rows.push_back({f.id.value, f.sweep_name, static_cast<std::int64_t>(f.attempt), opt(f.failure_class),
                           opt(f.last_error), f.axes_json});
  }
  if (format == Format::table) {
    print_table(counts, format, out);
    if (const std::int64_t pending = s.fits_pending(sweep); pending > 0) {
      out << "\n" << pending << " done run(s) still to be fitted (a worker stopped while fitting): the next "
          << "`sievebench work` completes them, or run `sievebench fit`\n";
    }
    if (!running.rows.empty()) {
      out << "\nrunning:\n";
      print_table(running, format, out);
    }
    if (!failed.rows.empty()) {
      out << "\nfailed:\n";
      print_table(failed, format, out);
    }
    return;
  }
  Table all{{"section", "sweep", "job", "queued", "running", "done", "failed", "cancelled", "total", "attempt",
             "worker", "progress", "reason", "error", "axes", "fits_pending"},
            {}};
  for (const auto& r : counts.rows) {
    all.rows.push_back({"counts", r[0], {}, r[1], r[2], r[3], r[4], r[5], r[6], {}, {}, {}, {}, {}, {}, r[7]});
  }
  for (const auto& r : running.rows) {
    all.rows.push_back({"running", r[1], r[0], {}, {}, {}, {}, {}, {}, r[2], r[3], r[4]});
  }
  for (const auto& r : failed.rows) {
    all.rows.push_back({"failed", r[1], r[0], {}, {}, {}, {}, {}, {}, r[2], {}, {}, r[3], r[4], r[5]});
  }
  for (auto& r : all.rows) r.resize(all.columns.size());
  print_table(all, format, out);
}

}  // namespace sievebench::cli
