#include "jobs/execution/worker.h"

#include <unistd.h>

#include <chrono>
#include <exception>
#include <new>
#include <sstream>
#include <thread>
#include <utility>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/sweep_store.h"
#include "db/migrations.h"
#include "jobs/documents/convert.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/io/problem.h"
#include "jobs/documents/scene_json.h"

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

enum class StopCause { none, shutdown, timeout, lease_lost };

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

JobReport Worker::process_job(const db::ClaimedJob& job) {
  const double start_s = clock_.now_s();
  const std::optional<double> limit_s = job.time_limit_s ? job.time_limit_s : o_.default_time_limit_s;
  solver::Scene scene;
  try {
    scene = parse_scene_text(job.params_json);
  } catch (const ProblemsError& e) {
    return finish_failed(job, db::FailureClass::invalid_scene, e.what(), false);
  } catch (const std::bad_alloc&) {
    return finish_failed(job, db::FailureClass::out_of_memory, "out of memory while parsing the scene", true);
  } catch (const std::exception& e) {
    return finish_failed(job, db::FailureClass::invalid_scene, e.what(), false);
  }

  StopCause cause = StopCause::none;
  double next_heartbeat_s = start_s + o_.lease_s / 3.0;
  double last_fraction = 0.0;
  solver::RunHooks hooks;
  hooks.progress_every_steps = o_.progress_every_steps;
  hooks.on_progress = [&](const solver::Progress& p) {
    const double now = clock_.now_s();
    last_fraction = p.fraction;
    if (stop_requested()) {
      cause = StopCause::shutdown;
      return false;
    }
    if (limit_s && now - start_s > *limit_s) {
      cause = StopCause::timeout;
      return false;
    }
    if (now >= next_heartbeat_s) {
      try {
        if (!db::heartbeat(c_, job.id, job.attempt, o_.identity.worker_id, o_.lease_s, p.fraction, now)) {
          cause = StopCause::lease_lost;
          return false;
        }
        next_heartbeat_s = now + o_.lease_s / 3.0;
      } catch (const db::DbError&) {
        // Transient (e.g. busy beyond the timeout): the lease still has 2/3 of its length left;
        // try again at the next progress call.
      }
    }
    return true;
  };

  std::optional<ResolutionChoice> resolution;
  if (scene.run.resolution) {
    try {
      const std::string family = resolution_family_key(scene);
      auto it = resolutions_.find(family);
      if (it == resolutions_.end()) {
        it = resolutions_.emplace(family, resolve_auto(scene, c_.path(), run_, hooks)).first;
        resolution = it->second;
      } else {
        // Same family, other seed: the stored choice's knob values applied to this scene.
        resolution = it->second;
        solver::Scene base = scene;
        base.run.resolution.reset();
        resolution->scene = apply_setting(base, resolution->setting);
        resolution->pilot_cpu_s = 0.0;
        resolution->pilot_runs = 0;
        resolution->reason += " (pilot reused from an earlier job of the same scene family)";
      }
      scene = resolution->scene;
    } catch (const ProblemsError& e) {
      return finish_failed(job, db::FailureClass::invalid_scene, std::string("resolution: ") + e.what(), false);
    } catch (const std::bad_alloc&) {
      return finish_failed(job, db::FailureClass::out_of_memory, "out of memory in the resolution pilot", true);
    } catch (const std::exception& e) {
      if (cause != StopCause::none) {
        // Timeout / shutdown / lease loss during the pilot: handled below like a stopped run.
      } else {
        return finish_failed(job, db::FailureClass::error, std::string("resolution failed: ") + e.what(), false);
      }
    }
  }

  solver::RunResult result;
  try {
    if (cause != StopCause::none) {
      result.stop_reason = solver::StopReason::stopped_by_hook;
    } else {
      result = run_(scene, hooks);
    }
  } catch (const solver::SceneError& e) {
    std::string msg = e.what();
    for (const auto& p : e.problems()) msg += "\n" + p.pointer + ": " + p.message;
    return finish_failed(job, db::FailureClass::invalid_scene, msg, false);
  } catch (const std::bad_alloc&) {
    return finish_failed(job, db::FailureClass::out_of_memory, "out of memory (std::bad_alloc) in the run", true);
  } catch (const std::exception& e) {
    return finish_failed(job, db::FailureClass::error, std::string("run failed: ") + e.what(), true);
  } catch (...) {
    return finish_failed(job, db::FailureClass::error, "run failed with a non-standard exception", true);
  }

  const double now = clock_.now_s();
  // A run that completed although the hook asked it to stop (the request came after its last
  // step) is stored like any other.
  if (result.stop_reason != solver::StopReason::stopped_by_hook) cause = StopCause::none;
  switch (cause) {
    case StopCause::shutdown: {
      JobReport rep = report(job, JobOutcome::released, std::nullopt, "released on shutdown");
      try {
        if (!db::release(c_, job.id, job.attempt, o_.identity.worker_id, now)) rep.outcome = JobOutcome::lease_lost;
      } catch (const std::exception& e) {
        rep.outcome = JobOutcome::abandoned;
        rep.message = std::string("release failed: ") + e.what();
      }
      return rep;
    }
    case StopCause::timeout: {
      std::ostringstream msg;
      msg << "wall-time limit " << seconds_text(*limit_s) << " exceeded after " << seconds_text(now - start_s)
          << " at " << static_cast<int>(100.0 * last_fraction) << "% of the run";
      return finish_failed(job, db::FailureClass::timeout, msg.str(), false);
    }
    case StopCause::lease_lost:
      return report(job, JobOutcome::lease_lost, std::nullopt, "lease lost (reclaimed or cancelled)");
    case StopCause::none: break;
  }
  if (result.stop_reason == solver::StopReason::unstable) {
    return finish_failed(job, db::FailureClass::unstable, instability_message(result), false);
  }
  if (result.stop_reason == solver::StopReason::stopped_by_hook) {
    return finish_failed(job, db::FailureClass::error, "run stopped without a request from the worker", true);
  }
  std::optional<db::RunId> run_id;
  try {
    RunProvenance prov{job.case_key, static_cast<std::uint64_t>(job.seed), o_.identity.worker_id, o_.solver_name};
    db::RunRecord record = to_run_record(result, prov);
    if (resolution) {
      nlohmann::json diag = nlohmann::json::parse(record.diagnostics_json);
      diag["resolution"] = resolution->to_json();
      record.diagnostics_json = diag.dump();
    }
    run_id = db::complete(c_, job.id, job.attempt, o_.identity.worker_id, record, clock_.now_s());
    if (!run_id) {
      return report(job, JobOutcome::lease_lost, std::nullopt, "lease lost before the result was stored");
    }
  } catch (const std::bad_alloc&) {
    return finish_failed(job, db::FailureClass::out_of_memory, "out of memory while storing the result", true);
  } catch (const std::exception& e) {
    return finish_failed(job, db::FailureClass::error, std::string("storing the result failed: ") + e.what(), true);
  }
  JobReport rep = report(job, JobOutcome::done, std::nullopt, {});
  if (o_.fit_after_run) fit_stored_run(job, *run_id, rep);
  return rep;
}

void Worker::fit_stored_run(const db::ClaimedJob& job, db::RunId run, JobReport& rep) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const RunFitReport fit = fit_run(c_, run, job.params_json, job.fit_models_json);
    rep.n_fits = fit.n_written;
  } catch (const std::exception& e) {
    rep.fit_error = std::string("fitting stopped: ") + e.what();
  } catch (...) {
    rep.fit_error = "fitting stopped by a non-standard exception";
  }
  rep.fit_wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
      job = db::claim_next(c_, o_.identity, o_.lease_s, clock_.now_s());
      consecutive_errors = 0;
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
