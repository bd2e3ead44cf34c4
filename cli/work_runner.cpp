#include "cli/work_runner.h"

#include <chrono>
#include <iostream>
#include <optional>
#include <sstream>
#include <vector>

#include "cli/progress.h"
#include "cli/stop_signals.h"
#include "jobs/io/clock.h"
#include "jobs/execution/pool.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {

int run_work(const WorkRequest& rq) {
  jobs::Service service = jobs::Service::open(rq.db_path, jobs::DbAccess::existing);
  StopSignals& signals = install_stop_handlers();
  const db::StateCounts before = service.counts();
  const std::int64_t finished_before = before.done + before.failed + before.cancelled;
  const auto start = std::chrono::steady_clock::now();
  const double start_s = jobs::SystemClock{}.now_s();
  ProgressLine progress("work", rq.progress && ProgressLine::is_terminal());

  jobs::LocalProcessBackend backend(rq.db_path);
  jobs::PoolOptions po;
  po.executions = rq.workers;
  po.lease_s = rq.lease_s;
  po.max_jobs = rq.max_jobs;
  auto has_work = [&service] {
    const db::StateCounts n = service.counts();
    return n.queued + n.running + service.fits_pending() > 0;
  };
  auto tick = [&] {
    if (!progress.enabled()) return;
    const db::StateCounts n = service.counts();
    const std::int64_t todo = n.total() - finished_before;
    const std::int64_t finished = n.done + n.failed + n.cancelled - finished_before;
    std::vector<std::optional<double>> running;
    for (const db::RunningJob& r : service.running()) running.push_back(r.progress);
    std::ostringstream detail;
    detail << finished << "/" << todo << " jobs, " << n.running << " running, " << n.failed << " failed";
    progress.update(queue_fraction(finished, todo, running), detail.str());
  };
  const jobs::PoolSummary sum = jobs::drive(backend, po, signals.count, has_work, tick);
  progress.finish();

  const db::StateCounts after = service.counts();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const std::string& m : sum.messages) std::cerr << "work: " << m << "\n";
  // Our own workers' share: other `work` processes may be draining the same queue.
  const std::int64_t finished = service.finished_by(backend.worker_ids(), start_s);
  const std::int64_t pending = service.fits_pending();
  std::cout << "work: " << finished << " jobs finished in " << static_cast<long>(wall_s * 10.0) / 10.0 << " s with "
            << rq.workers << " workers"
            << (sum.restarted ? " (" + std::to_string(sum.restarted) + " restarted)" : std::string()) << "; queue: "
            << after.queued << " queued, " << after.running << " running, " << after.done << " done, "
            << after.failed << " failed, " << after.cancelled << " cancelled"
            << (pending > 0 ? ", " + std::to_string(pending) + " runs to fit" : std::string()) << "\n";
  if (sum.forced) {
    std::cerr << "work: interrupted again; the workers were killed, " << sum.jobs_recorded
              << " running job(s) recorded as crash (retried while attempts remain)\n";
    return 1;
  }
  if (sum.interrupted) {
    std::cerr << "work: interrupted; running jobs were released back to the queue\n";
    return 1;
  }
  if (sum.failed > 0 && after.queued + after.running > 0) return 1;
  return 0;
}

}  // namespace sievebench::cli
