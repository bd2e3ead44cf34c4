#include "jobs/execution/pool.h"

#include <signal.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/settle_store.h"
#include "db/sqlite.h"
#include "jobs/io/child_process.h"
#include "jobs/io/clock.h"
#include "jobs/execution/worker.h"

namespace sievebench::jobs {
namespace {

// Delay before a crashed worker's job may be claimed again (lets a crash loop show in the history
// instead of spinning).
constexpr double kCrashRetryDelay_s = 1.0;

std::string number_text(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

LocalProcessBackend::LocalProcessBackend(std::string db_path, std::string executable,
                                         std::vector<std::string> extra_worker_args)
    : db_path_(std::move(db_path)), executable_(std::move(executable)), extra_args_(std::move(extra_worker_args)) {}

LocalProcessBackend::~LocalProcessBackend() {
  // Never leave orphans: a supervisor that is unwinding stops its workers and reaps them.
  for (auto& [id, child] : children_) {
    if (child.ended) continue;
    ::kill(child.pid, SIGTERM);
  }
  for (auto& [id, child] : children_) {
    if (child.ended) continue;
    int status = 0;
    ::waitpid(child.pid, &status, 0);
  }
}

std::string LocalProcessBackend::submit(const ExecutionRequest& request) {
  std::vector<std::string> args{executable_, "worker", "--db", db_path_, "--lease-s", number_text(request.lease_s)};
  if (request.max_jobs > 0) {
    args.push_back("--max-jobs");
    args.push_back(std::to_string(request.max_jobs));
  }
  args.insert(args.end(), extra_args_.begin(), extra_args_.end());
  ChildOptions child;
  child.output = ChildOptions::Output::inherited;  // the worker's own messages go where ours go
  const pid_t pid = spawn_child(args, child);      // ChildProcessError if it cannot be started
  const std::string id = std::to_string(pid);
  children_[id] = Child{pid, false, std::nullopt};
  return id;
}

ExecutionStatus LocalProcessBackend::on_exit(Child& child, int wait_status) {
  ExecutionStatus st;
  st.external_id = std::to_string(child.pid);
  const std::string worker_id = local_worker_id(child.pid);
  db::FailureReport report;
  const ChildEnd end = decode_wait_status(wait_status);
  if (end.signal != 0) {
    st.signal = end.signal;
    st.message = "worker " + worker_id + " killed by signal " + std::to_string(*st.signal) + " (" +
                 ::strsignal(*st.signal) + ")";
    report.failure_class = db::FailureClass::crash;
    report.signal = st.signal;
  } else {
    st.exit_code = end.exit_code;
    st.message = "worker " + worker_id + " exited with code " + std::to_string(*st.exit_code);
    if (*st.exit_code > 128 && *st.exit_code <= 128 + 64 && !child.cancelled) {
      const int sig = *st.exit_code - 128;
      st.message = "worker " + worker_id + " was stopped by signal " + std::to_string(sig) + " (" + ::strsignal(sig) +
                   ") that this supervisor did not send; it released its job";
    }
    report.failure_class = db::FailureClass::error;
    report.exit_code = st.exit_code;
  }
  const bool abnormal = st.signal || (st.exit_code && *st.exit_code != 0);
  st.state = !abnormal ? ExecutionState::finished : child.cancelled ? ExecutionState::cancelled : ExecutionState::failed;
  if (abnormal) {
    report.message = st.message;
    report.retryable = db::default_retryable(report.failure_class);
    report.retry_delay_s = kCrashRetryDelay_s;
    try {
      db::Connection c = db::Connection::open(db_path_);
      const SystemClock clock;
      for (const db::RunningJob& j : db::list_running(c)) {
        if (j.leased_by != worker_id) continue;
        if (db::fail(c, j.id, j.attempt, worker_id, report, clock.now_s())) {
          st.failed_jobs.push_back(j.id);
          st.message += "; job " + std::to_string(j.id.value) + " attempt " + std::to_string(j.attempt) +
                        " recorded as " + std::string(db::to_string(report.failure_class));
        }
      }
      for (const db::SettleLease& l : db::settles_leased_by(c, worker_id)) {
        if (db::fail_settle(c, l.id, l.attempt, worker_id, report, clock.now_s())) {
          st.message += "; shared settle " + std::to_string(l.id.value) + " attempt " + std::to_string(l.attempt) +
                        " recorded as " + std::string(db::to_string(report.failure_class));
        }
      }
      if (const std::int64_t n = db::release_fit_leases(c, worker_id); n > 0) {
        st.message += "; fitting of " + std::to_string(n) + " run(s) left pending for the next worker";
      }
    } catch (const std::exception& e) {
      st.message += "; could not record its job (the lease will expire): " + std::string(e.what());
    }
  }
  return st;
}

std::vector<ExecutionStatus> LocalProcessBackend::poll(const std::vector<std::string>& external_ids) {
  std::vector<ExecutionStatus> out;
  for (const std::string& id : external_ids) {
    auto it = children_.find(id);
    if (it == children_.end()) {
      out.push_back({id, ExecutionState::failed, std::nullopt, std::nullopt, "unknown execution", {}});
      continue;
    }
    Child& child = it->second;
    if (!child.ended) {
      int status = 0;
      const pid_t r = ::waitpid(child.pid, &status, WNOHANG);
      if (r == child.pid) child.ended = on_exit(child, status);
    }
    if (child.ended) {
      out.push_back(*child.ended);
    } else {
      out.push_back({id, ExecutionState::running, std::nullopt, std::nullopt, {}, {}});
    }
  }
  return out;
}

std::vector<std::string> LocalProcessBackend::worker_ids() const {
  std::vector<std::string> out;
  for (const auto& [id, child] : children_) out.push_back(local_worker_id(child.pid));
  return out;
}

void LocalProcessBackend::cancel(const std::vector<std::string>& external_ids, bool force) {
  for (const std::string& id : external_ids) {
    auto it = children_.find(id);
    if (it == children_.end() || it->second.ended) continue;
    it->second.cancelled = true;
    ::kill(it->second.pid, force ? SIGKILL : SIGTERM);
  }
}

PoolSummary drive(Backend& backend, const PoolOptions& o, const std::atomic<int>& stop_signals,
                  const std::function<bool()>& has_work, const std::function<void()>& on_tick) {
  if (o.executions < 1) throw std::invalid_argument("executions must be >= 1");
  PoolSummary sum;
  const int max_restarts = o.max_restarts >= 0 ? o.max_restarts : 2 * o.executions;
  std::map<std::string, ExecutionRequest> live;
  for (int i = 0; i < o.executions; ++i) {
    ExecutionRequest req;
    req.lease_s = o.lease_s;
    if (o.max_jobs > 0) {
      req.max_jobs = o.max_jobs / o.executions + (i < o.max_jobs % o.executions ? 1 : 0);
      if (req.max_jobs == 0) continue;
    }
    live[backend.submit(req)] = req;
    ++sum.started;
  }
  int signals_seen = 0;
  auto cancel_started = std::chrono::steady_clock::time_point{};
  bool forced = false;
  while (!live.empty()) {
    std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_interval_s));
    const int signals = stop_signals.load();
    std::vector<std::string> ids;
    for (const auto& [id, req] : live) ids.push_back(id);
    if (signals > signals_seen) {
      if (signals_seen == 0) {
        sum.interrupted = true;
        cancel_started = std::chrono::steady_clock::now();
        backend.cancel(ids, false);
      }
      if (signals >= 2 && !forced) {
        forced = true;
        backend.cancel(ids, true);
      }
      signals_seen = signals;
    }
    if (sum.interrupted && !forced &&
        std::chrono::steady_clock::now() - cancel_started > std::chrono::duration<double>(o.stop_grace_s)) {
      forced = true;
      backend.cancel(ids, true);
    }
    for (const ExecutionStatus& st : backend.poll(ids)) {
      if (st.state == ExecutionState::running) continue;
      const ExecutionRequest req = live.at(st.external_id);
      live.erase(st.external_id);
      sum.jobs_recorded += static_cast<std::int64_t>(st.failed_jobs.size());
      switch (st.state) {
        case ExecutionState::finished: ++sum.finished; break;
        case ExecutionState::cancelled: ++sum.cancelled; break;
        case ExecutionState::failed: ++sum.failed; break;
        case ExecutionState::running: break;
      }
      if (st.state == ExecutionState::failed) {
        sum.messages.push_back(st.message);
        if (!sum.interrupted && sum.restarted < max_restarts && has_work()) {
          live[backend.submit(req)] = req;
          ++sum.started;
          ++sum.restarted;
        }
      }
    }
    if (on_tick) on_tick();
  }
  sum.forced = forced;
  return sum;
}

}  // namespace sievebench::jobs
