#include "jobs/execution/attempt.h"

#include <chrono>
#include <exception>
#include <new>
#include <utility>

#include "db/job_queue.h"
#include "db/sweep_store.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/documents/scene_json.h"
#include "jobs/io/problem.h"

namespace sievebench::jobs {
namespace {

AttemptFailure failure(db::FailureClass cls, std::string message) {
  return AttemptFailure{cls, std::move(message), db::default_retryable(cls)};
}

// Why the run's hook stopped it (StopRequest kinds, plus the attempt's own limit).
struct StopCause {
  enum class Kind { none, limit, probe } kind = Kind::none;
  StopRequest request;
};

// The resolved scene for `scene` (which asks for "resolution": "auto"), reusing the family's earlier
// choice from the cache when there is one.
ResolutionChoice resolve(const solver::Scene& scene, const AttemptContext& ctx, const solver::RunHooks& hooks) {
  const std::string family = resolution_family_key(scene);
  if (ctx.resolutions != nullptr) {
    const auto it = ctx.resolutions->find(family);
    if (it != ctx.resolutions->end()) {
      // Same family, other seed: the stored choice's knob values applied to this scene.
      ResolutionChoice reused = it->second;
      solver::Scene base = scene;
      base.run.resolution.reset();
      reused.scene = apply_setting(base, reused.setting);
      reused.pilot_cpu_s = 0.0;
      reused.pilot_runs = 0;
      reused.reason += " (pilot reused from an earlier job of the same scene family)";
      return reused;
    }
  }
  ResolutionChoice chosen = resolve_auto(scene, ctx.db_path, ctx.run, hooks);
  if (ctx.resolutions != nullptr) ctx.resolutions->emplace(family, chosen);
  return chosen;
}

}  // namespace

AttemptOutcome run_attempt(std::string_view scene_json, const AttemptContext& ctx) {
  const Clock& clock = *ctx.clock;
  const double start_s = clock.now_s();
  auto elapsed_s = [&] { return clock.now_s() - start_s; };
  solver::Scene scene;
  try {
    scene = parse_scene_text(scene_json);
  } catch (const std::bad_alloc&) {
    return failure(db::FailureClass::out_of_memory, "out of memory while parsing the scene");
  } catch (const std::exception& e) {
    return failure(db::FailureClass::invalid_scene, e.what());
  }

  StopCause cause;
  double last_fraction = 0.0;
  solver::RunHooks hooks;
  hooks.progress_every_steps = ctx.progress_every_steps;
  hooks.on_progress = [&](const solver::Progress& p) {
    last_fraction = p.fraction;
    if (ctx.stop) {
      if (std::optional<StopRequest> r = ctx.stop(p)) {
        cause = {StopCause::Kind::probe, std::move(*r)};
        return false;
      }
    }
    if (ctx.time_limit_s && elapsed_s() > *ctx.time_limit_s) {
      cause.kind = StopCause::Kind::limit;
      return false;
    }
    return true;
  };

  std::optional<ResolutionChoice> resolution;
  if (scene.run.resolution) {
    try {
      resolution = resolve(scene, ctx, hooks);
      scene = resolution->scene;
    } catch (const ProblemsError& e) {
      return failure(db::FailureClass::invalid_scene, std::string("resolution: ") + e.what());
    } catch (const std::bad_alloc&) {
      return failure(db::FailureClass::out_of_memory, "out of memory in the resolution pilot");
    } catch (const std::exception& e) {
      // A pilot run stopped by the hook (limit, probe) is handled below like a stopped run.
      if (cause.kind == StopCause::Kind::none) {
        AttemptFailure f = failure(db::FailureClass::error, std::string("resolution failed: ") + e.what());
        f.retryable = false;  // the same scene and study fail the same way again
        return f;
      }
    }
  }

  solver::RunResult result;
  try {
    if (cause.kind != StopCause::Kind::none) {
      result.stop_reason = solver::StopReason::stopped_by_hook;
    } else {
      result = ctx.run(scene, hooks);
    }
  } catch (const solver::SceneError& e) {
    std::string msg = e.what();
    for (const auto& p : e.problems()) msg += "\n" + p.pointer + ": " + p.message;
    return failure(db::FailureClass::invalid_scene, msg);
  } catch (const std::bad_alloc&) {
    return failure(db::FailureClass::out_of_memory, "out of memory (std::bad_alloc) in the run");
  } catch (const std::exception& e) {
    return failure(db::FailureClass::error, std::string("run failed: ") + e.what());
  } catch (...) {
    return failure(db::FailureClass::error, "run failed with a non-standard exception");
  }

  // A run that completed although the hook asked it to stop (the request came after its last
  // step) is kept like any other.
  if (result.stop_reason != solver::StopReason::stopped_by_hook) cause.kind = StopCause::Kind::none;
  const std::string at = " after " + seconds_text(elapsed_s()) + " at " +
                         std::to_string(static_cast<int>(100.0 * last_fraction)) + "% of the run";
  switch (cause.kind) {
    case StopCause::Kind::limit:
      return failure(db::FailureClass::timeout, "wall-time limit " + seconds_text(*ctx.time_limit_s) + " exceeded" + at);
    case StopCause::Kind::probe:
      if (cause.request.kind == StopRequest::Kind::timeout) {
        return failure(db::FailureClass::timeout, cause.request.reason + at);
      }
      return AttemptStopped{cause.request.kind};
    case StopCause::Kind::none: break;
  }
  if (result.stop_reason == solver::StopReason::unstable) {
    return failure(db::FailureClass::unstable, instability_message(result));
  }
  if (result.stop_reason == solver::StopReason::stopped_by_hook) {
    return failure(db::FailureClass::error, "run stopped without a stop request");
  }
  return AttemptRun{std::move(result), std::move(resolution), elapsed_s()};
}

db::RunRecord attempt_run_record(const solver::RunResult& result, const RunProvenance& provenance,
                                 const std::optional<nlohmann::json>& resolution) {
  db::RunRecord record = to_run_record(result, provenance);
  if (resolution) {
    nlohmann::json diag = nlohmann::json::parse(record.diagnostics_json);
    diag["resolution"] = *resolution;
    record.diagnostics_json = diag.dump();
  }
  return record;
}

StoredAttempt store_attempt(db::Connection& c, const AttemptFence& fence, const db::RunRecord& record, double now_s,
                            bool fit, const std::optional<FitInputs>& inputs) {
  StoredAttempt out;
  out.run = db::complete(c, fence.job, fence.attempt, fence.worker_id, record, now_s);
  if (!out.run || !fit) return out;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (inputs) {
      out.n_fits = fit_run(c, *out.run, inputs->scene_json, inputs->fit_models_json).n_written;
    } else {
      const std::optional<db::JobDetail> job = db::job_detail(c, fence.job);
      const std::optional<db::SweepRow> sweep = job ? db::get_sweep(c, job->job.sweep_id) : std::nullopt;
      if (!job || !sweep) {
        out.fit_error = "fitting stopped: the job or its sweep was deleted meanwhile";
      } else {
        out.n_fits = fit_run(c, *out.run, job->job.params_json, sweep->fit_models_json).n_written;
      }
    }
  } catch (const std::exception& e) {
    out.fit_error = std::string("fitting stopped: ") + e.what();
  } catch (...) {
    out.fit_error = "fitting stopped by a non-standard exception";
  }
  out.fit_wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sievebench::jobs
