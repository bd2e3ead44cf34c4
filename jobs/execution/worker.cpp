#include "jobs/execution/worker.h"

#include <unistd.h>

#include <chrono>
#include <exception>
#include <new>
#include <thread>
#include <type_traits>
#include <variant>
#include <utility>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/sweep_store.h"
#include "db/migrations.h"
#include "db/settle_store.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/io/canonical.h"

namespace sievebench::jobs {
namespace {

// A report of the claimed job's attempt (fitting fields at their defaults).
JobReport report(const db::ClaimedJob& job, JobOutcome outcome, std::optional<db::FailureClass> cls,
                 std::string message) {
  JobReport r;
  r.job = job.id;
  r.attempt = job.attempt;
  r.outcome = outcome;
  r.failure_class = cls;
  r.message = std::move(message);
  return r;
}

}  // namespace

std::string_view to_string(JobOutcome outcome) {
  switch (outcome) {
    case JobOutcome::done: return "done";
    case JobOutcome::failed: return "failed";
    case JobOutcome::requeued: return "requeued";
    case JobOutcome::released: return "released";
    case JobOutcome::lease_lost: return "lease_lost";
    case JobOutcome::abandoned: return "abandoned";
  }
  return "?";
}

std::string local_worker_id(long pid) {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return std::string(host[0] ? host : "localhost") + ":" + std::to_string(pid);
}

db::WorkerInfo local_worker_info(long pid) {
  db::WorkerInfo w;
  w.worker_id = local_worker_id(pid);
  w.backend = "local";
  const std::string id = w.worker_id;
  w.host = id.substr(0, id.rfind(':'));
  w.pid = pid;
  return w;
}

Worker::Worker(db::Connection& connection, const Clock& clock, RunFunction run, WorkerOptions options,
               const std::atomic<bool>* stop, std::function<void(double)> sleep)
    : c_(connection), clock_(clock), run_(std::move(run)), o_(std::move(options)), stop_(stop),
      sleep_(std::move(sleep)) {
  if (!sleep_) {
    sleep_ = [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  }
}

JobReport Worker::finish_failed(const db::ClaimedJob& job, db::FailureClass cls, const std::string& message,
                                bool retryable) {
  JobReport rep = report(job, JobOutcome::failed, cls, message);
  db::FailureReport f;
  f.failure_class = cls;
  f.message = message;
  f.retryable = retryable;
  f.retry_delay_s = o_.retry_delay_s;
  try {
    const auto state = db::fail(c_, job.id, job.attempt, o_.identity.worker_id, f, clock_.now_s());
    if (!state) {
      rep.outcome = JobOutcome::lease_lost;
    } else if (*state == db::JobState::queued) {
      rep.outcome = JobOutcome::requeued;
    }
  } catch (const std::exception& e) {
    rep.outcome = JobOutcome::abandoned;
    rep.message = message + "; recording the failure failed: " + e.what();
  }
  return rep;
}

SettleReport Worker::process_settle(const db::ClaimedSettle& settle) {
  SettleReport rep;
  rep.settle = settle.id;
  rep.group_hash = settle.group_hash;
  rep.attempt = settle.attempt;
  const AttemptContext ctx = attempt_context(settle.time_limit_s, [&](const solver::Progress&, double now) {
    return db::heartbeat_settle(c_, settle.id, settle.attempt, o_.identity.worker_id, o_.lease_s, now);
  });
  SettleOutcome outcome = run_settle_attempt(settle.scene_json, ctx);
  try {
    std::visit(
        [&](auto& o) {
          using T = std::decay_t<decltype(o)>;
          if constexpr (std::is_same_v<T, SettleRun>) {
            db::SettleBed bed;
            bed.text = std::move(o.text);
            bed.sha = sha256_hex(bed.text);
            bed.solver_version = solver_version_text(o_.solver_name);
            bed.wall_s = o.wall_s;
            bed.cpu_s = o.cpu_s;
            bed.steps = o.steps;
            rep.outcome = db::complete_settle(c_, settle.id, settle.attempt, o_.identity.worker_id, bed, clock_.now_s())
                              ? JobOutcome::done
                              : JobOutcome::lease_lost;
          } else if constexpr (std::is_same_v<T, AttemptFailure>) {
            rep.message = o.message;
            rep.failure_class = o.failure_class;
            db::FailureReport f;
            f.failure_class = o.failure_class;
            f.message = o.message;
            f.retryable = o.retryable;
            f.retry_delay_s = o_.retry_delay_s;
            const auto state = db::fail_settle(c_, settle.id, settle.attempt, o_.identity.worker_id, f, clock_.now_s());
            rep.outcome = !state                               ? JobOutcome::lease_lost
                          : *state == db::SettleState::queued ? JobOutcome::requeued
                                                              : JobOutcome::failed;
          } else {
            rep.outcome = o.kind == StopRequest::Kind::release &&
                                  db::release_settle(c_, settle.id, settle.attempt, o_.identity.worker_id, clock_.now_s())
                              ? JobOutcome::released
                              : JobOutcome::lease_lost;
          }
        },
        outcome);
  } catch (const std::exception& e) {
    // The lease expires and another worker settles again.
    rep.outcome = JobOutcome::abandoned;
    rep.message += (rep.message.empty() ? "" : "; ") + std::string("recording the settle failed: ") + e.what();
  }
  return rep;
}

AttemptContext Worker::attempt_context(std::optional<double> time_limit_s, LeaseRenewal renew) {
  AttemptContext ctx;
  ctx.run = run_;
  ctx.clock = &clock_;
  ctx.time_limit_s = time_limit_s ? time_limit_s : o_.default_time_limit_s;
  ctx.progress_every_steps = o_.progress_every_steps;
  ctx.db_path = c_.path();
  ctx.resolutions = &resolutions_;
  // Shutdown requests and the fenced heartbeat (every lease_s / 3 of Clock time).
  ctx.stop = [this, renew = std::move(renew), next_heartbeat_s = clock_.now_s() + o_.lease_s / 3.0](
                 const solver::Progress& p) mutable -> std::optional<StopRequest> {
    if (stop_requested()) return StopRequest{StopRequest::Kind::release, "released on shutdown"};
    const double now = clock_.now_s();
    if (now >= next_heartbeat_s) {
      try {
        if (!renew(p, now)) return StopRequest{StopRequest::Kind::lease_lost, "lease lost (reclaimed or cancelled)"};
        next_heartbeat_s = now + o_.lease_s / 3.0;
      } catch (const db::DbError&) {
        // Transient (e.g. busy beyond the timeout): the lease still has 2/3 of its length left;
        // try again at the next progress call.
      }
    }
    return std::nullopt;
  };
  return ctx;
}

JobReport Worker::process_job(const db::ClaimedJob& job) {
  AttemptContext ctx = attempt_context(job.time_limit_s, [&](const solver::Progress& p, double now) {
    return db::heartbeat(c_, job.id, job.attempt, o_.identity.worker_id, o_.lease_s, p.fraction, now);
  });
  if (job.bed) ctx.bed = &*job.bed;

  AttemptOutcome outcome = run_attempt(job.params_json, ctx);
  return std::visit(
      [&](auto& o) -> JobReport {
        using T = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<T, AttemptFailure>) {
          return finish_failed(job, o.failure_class, o.message, o.retryable);
        } else if constexpr (std::is_same_v<T, AttemptStopped>) {
          return finish_stopped(job, o.kind);
        } else {
          return store_run(job, o);
        }
      },
      outcome);
}

JobReport Worker::finish_stopped(const db::ClaimedJob& job, StopRequest::Kind kind) {
  switch (kind) {
    case StopRequest::Kind::release: {
      JobReport rep = report(job, JobOutcome::released, std::nullopt, "released on shutdown");
      try {
        if (!db::release(c_, job.id, job.attempt, o_.identity.worker_id, clock_.now_s())) {
          rep.outcome = JobOutcome::lease_lost;
        }
      } catch (const std::exception& e) {
        rep.outcome = JobOutcome::abandoned;
        rep.message = std::string("release failed: ") + e.what();
      }
      return rep;
    }
    case StopRequest::Kind::lease_lost:
    case StopRequest::Kind::timeout:  // never a stop: run_attempt makes it a timeout failure
      break;
  }
  return report(job, JobOutcome::lease_lost, std::nullopt, "lease lost (reclaimed or cancelled)");
}

JobReport Worker::store_run(const db::ClaimedJob& job, const AttemptRun& run) {
  StoredAttempt stored;
  try {
    const RunProvenance prov{job.case_key, static_cast<std::uint64_t>(job.seed), o_.identity.worker_id,
                             o_.solver_name};
    std::optional<nlohmann::json> resolution;
    if (run.resolution) resolution = run.resolution->to_json();
    db::RunRecord record = attempt_run_record(run.result, prov, resolution);
    if (job.bed) record.settle_group = job.bed->group_hash;
    stored = store_attempt(c_, AttemptFence{job.id, job.attempt, o_.identity.worker_id}, record, clock_.now_s(),
                           o_.fit_after_run, FitInputs{job.params_json, job.fit_models_json});
  } catch (const std::bad_alloc&) {
    return finish_failed(job, db::FailureClass::out_of_memory, "out of memory while storing the result", true);
  } catch (const std::exception& e) {
    return finish_failed(job, db::FailureClass::error, std::string("storing the result failed: ") + e.what(), true);
  }
  if (!stored.run) return report(job, JobOutcome::lease_lost, std::nullopt, "lease lost before the result was stored");
  JobReport rep = report(job, JobOutcome::done, std::nullopt, {});
  rep.n_fits = stored.n_fits;
  rep.fit_wall_time_s = stored.fit_wall_time_s;
  rep.fit_error = stored.fit_error;
  return rep;
}

Worker::PendingFitOutcome Worker::fit_pending_run() {
  try {
    const std::optional<db::PendingFit> p = db::claim_pending_fit(c_, o_.identity.worker_id, o_.lease_s, clock_.now_s());
    if (!p) return PendingFitOutcome::none;
    const std::optional<db::JobDetail> job = db::job_detail(c_, p->job);
    const std::optional<db::SweepRow> sweep = job ? db::get_sweep(c_, job->job.sweep_id) : std::nullopt;
    if (!job || !sweep) return PendingFitOutcome::failed;  // deleted meanwhile (the run went with it)
    fit_run(c_, p->run, job->job.params_json, sweep->fit_models_json);  // clears fits_pending
    return PendingFitOutcome::fitted;
  } catch (...) {
    // A database error or a model list that cannot be fitted: the run stays pending and its fit
    // lease expires (so this worker does not loop on it); `sievebench fit` reports the reason.
    return PendingFitOutcome::failed;
  }
}

WorkerSummary Worker::run_loop(const std::function<void(const JobReport&)>& on_job) {
  constexpr int kMaxConsecutiveDbErrors = 20;
  int consecutive_errors = 0;
  WorkerSummary sum;
  while (!stop_requested() && (o_.max_jobs <= 0 || sum.claimed < o_.max_jobs)) {
    std::optional<db::ClaimedJob> job;
    try {
      std::optional<db::ClaimedWork> work = db::claim_work(c_, o_.identity, o_.lease_s, clock_.now_s());
      consecutive_errors = 0;
      if (work && std::holds_alternative<db::ClaimedSettle>(*work)) {
        // A shared settle: not a job (max_jobs and on_job count jobs only).
        const SettleReport rep = process_settle(std::get<db::ClaimedSettle>(*work));
        switch (rep.outcome) {
          case JobOutcome::done: ++sum.settles_done; break;
          case JobOutcome::failed: ++sum.settles_failed; break;
          case JobOutcome::requeued:
          case JobOutcome::released:
          case JobOutcome::lease_lost:
          case JobOutcome::abandoned: break;
        }
        continue;
      }
      if (work) job = std::move(std::get<db::ClaimedJob>(*work));
    } catch (const db::DbError&) {
      // Busy beyond the timeout: try again; a database that keeps failing ends the worker.
      if (++consecutive_errors >= kMaxConsecutiveDbErrors) throw;
      sleep_(o_.idle_poll_s);
      continue;
    }
    if (!job) {
      if (o_.fit_after_run) {
        const PendingFitOutcome f = fit_pending_run();
        if (f == PendingFitOutcome::fitted) ++sum.pending_fits_done;
        if (f != PendingFitOutcome::none) continue;
      }
      if (o_.exit_when_drained) {
        std::optional<db::StateCounts> n;
        std::int64_t fits_elsewhere = 0;
        try {
          n = db::counts_by_state(c_);
          // Pending fits leased by another worker: fitted by it, or claimable here once its lease
          // expires (like a running job of a dead worker). Those this worker failed to fit itself
          // do not keep it alive.
          if (o_.fit_after_run) fits_elsewhere = db::count_fits_pending_elsewhere(c_, o_.identity.worker_id);
        } catch (const db::DbError&) {
          if (++consecutive_errors >= kMaxConsecutiveDbErrors) throw;
        }
        if (n && n->queued == 0 && n->running == 0 && fits_elsewhere == 0) break;
      }
      sleep_(o_.idle_poll_s);
      continue;
    }
    ++sum.claimed;
    const JobReport rep = process_job(*job);
    switch (rep.outcome) {
      case JobOutcome::done: ++sum.done; break;
      case JobOutcome::failed: ++sum.failed; break;
      case JobOutcome::requeued: ++sum.requeued; break;
      case JobOutcome::released: ++sum.released; break;
      case JobOutcome::lease_lost: ++sum.lease_lost; break;
      case JobOutcome::abandoned: ++sum.abandoned; break;
    }
    if (on_job) on_job(rep);
  }
  sum.stopped = stop_requested();
  return sum;
}

WorkerSummary run_worker(const std::string& db_path, RunFunction run, WorkerOptions options,
                         const std::atomic<bool>* stop, const std::function<void(const JobReport&)>& on_job) {
  db::Connection c = db::Connection::open(db_path);
  db::migrate(c);
  const SystemClock clock;
  Worker worker(c, clock, std::move(run), std::move(options), stop);
  return worker.run_loop(on_job);
}

}  // namespace sievebench::jobs
