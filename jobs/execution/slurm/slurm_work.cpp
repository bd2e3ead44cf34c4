#include "jobs/execution/slurm/slurm_work.h"

#include <chrono>
#include <map>
#include <stdexcept>
#include <thread>

#include "db/job_queue.h"
#include "db/sqlite.h"

namespace sievebench::jobs::slurm {

SlurmWorkSummary drive_slurm(SlurmBackend& backend, const SlurmWorkOptions& o, const std::string& db_path,
                             const std::atomic<int>& stop_signals,
                             const std::function<void(const std::string&)>& on_event) {
  if (!(o.poll_interval_s > 0) || o.poll_interval_s > o.backend.lease_s / 3.0) {
    throw std::invalid_argument("--poll-s must be in (0, --lease-s / 3] so that leases are renewed in time");
  }
  db::Connection c = db::Connection::open(db_path);
  SlurmWorkSummary sum;
  auto flush = [&] {
    for (const std::string& e : backend.take_events()) {
      if (on_event) on_event(e);
    }
  };
  std::vector<std::string> live = backend.adopt();
  sum.adopted = static_cast<int>(live.size());
  flush();
  while (true) {
    if (stop_signals.load() > 0) {
      sum.interrupted = true;
      break;
    }
    const std::int64_t left = o.max_jobs > 0 ? o.max_jobs - backend.claimed() : 0;
    if (o.max_jobs <= 0 || left > 0) {
      ExecutionRequest rq;
      rq.max_jobs = left;
      rq.lease_s = o.backend.lease_s;
      try {
        if (auto id = backend.submit_ready(rq)) {
          live.push_back(*id);
          ++sum.batches;
        }
      } catch (const SharedSettleUnsupported&) {
        throw;  // not transient: the loop would wait for those jobs forever
      } catch (const std::exception& e) {
        if (on_event) on_event(std::string("submission failed: ") + e.what());
      }
    }
    flush();
    if (!live.empty()) {
      std::vector<std::string> still;
      const std::vector<ExecutionStatus> statuses = backend.poll(live);
      flush();
      for (const ExecutionStatus& st : statuses) {
        if (st.state == ExecutionState::running) {
          still.push_back(st.external_id);
        } else if (on_event) {
          on_event(st.message + " (ended)");
        }
      }
      live.swap(still);
    }
    if (live.empty()) {
      const bool more_allowed = o.max_jobs <= 0 || backend.claimed() < o.max_jobs;
      if (!more_allowed || db::counts_by_state(c).queued == 0) break;
    }
    // Sleep in small steps so that a stop signal is seen at once.
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.poll_interval_s);
    while (std::chrono::steady_clock::now() < until && stop_signals.load() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  sum.claimed = backend.claimed();
  return sum;
}

int run_slurm_work(const SlurmWorkOptions& o, const std::atomic<int>& stop_signals, std::ostream& out,
                   std::ostream& err) {
  CommandSlurmClient client(o.slurm_process);
  const SystemClock clock;
  SlurmBackend backend(o.backend, client, clock);
  const auto start = std::chrono::steady_clock::now();
  const SlurmWorkSummary sum = drive_slurm(backend, o, o.backend.db_path, stop_signals,
                                           [&out](const std::string& e) { out << "work: slurm: " << e << std::endl; });
  db::Connection c = db::Connection::open(o.backend.db_path);
  const db::StateCounts n = db::counts_by_state(c);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out << "work: slurm: " << sum.claimed << " jobs in " << sum.batches << " batches"
      << (sum.adopted ? " (+" + std::to_string(sum.adopted) + " adopted)" : std::string()) << " in "
      << static_cast<long>(wall_s * 10.0) / 10.0 << " s; queue: " << n.queued << " queued, " << n.running
      << " running, " << n.done << " done, " << n.failed << " failed, " << n.cancelled << " cancelled\n";
  if (sum.interrupted) {
    err << "work: interrupted; submitted Slurm tasks keep running: run `sievebench work --backend slurm` with the "
           "same --shared-dir within "
        << o.backend.lease_s << " s to collect them, or `sievebench cancel`\n";
    return 1;
  }
  return 0;
}

}  // namespace sievebench::jobs::slurm
