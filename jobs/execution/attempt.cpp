#include "jobs/execution/attempt.h"

#include <chrono>
#include <exception>
#include <new>
#include <sstream>
#include <type_traits>
#include <utility>

#include "db/job_queue.h"
#include "db/sweep_store.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/documents/scene_json.h"
#include "jobs/documents/settle_group.h"
#include "jobs/execution/shared_settle.h"
#include "solver/saved_state.h"
#include "jobs/io/problem.h"

namespace sievebench::jobs {
namespace {

AttemptFailure failure(db::FailureClass cls, std::string message) {
  return AttemptFailure{cls, std::move(message), db::default_retryable(cls)};
}

// The attempt's clock and stop hook: the backend's probe, then the attempt's own wall-time limit
// (which covers the resolution pilot and the run), and what a stopped run becomes.
class Watch {
 public:
  explicit Watch(const AttemptContext& ctx) : ctx_(ctx), start_s_(ctx.clock->now_s()) {}
  double elapsed_s() const { return ctx_.clock->now_s() - start_s_; }
  bool stopped() const { return kind_ != Kind::none; }

  solver::RunHooks hooks() {
    solver::RunHooks hooks;
    hooks.progress_every_steps = ctx_.progress_every_steps;
    hooks.on_progress = [this](const solver::Progress& p) {
      last_fraction_ = p.fraction;
      if (ctx_.stop) {
        if (std::optional<StopRequest> r = ctx_.stop(p)) {
          kind_ = Kind::probe;
          request_ = std::move(*r);
          return false;
        }
      }
      if (ctx_.time_limit_s && elapsed_s() > *ctx_.time_limit_s) {
        kind_ = Kind::limit;
        return false;
      }
      return true;
    };
    return hooks;
  }

  // The outcome of a run the hook stopped (a timeout failure, or a stop of the backend); nullopt when
  // it was not stopped. A run that completed although the hook asked it to stop (the request came
  // after its last step) is kept like any other.
  std::optional<AttemptOutcome> outcome(const solver::RunResult& result) {
    if (result.stop_reason != solver::StopReason::stopped_by_hook) kind_ = Kind::none;
    const std::string at = " after " + seconds_text(elapsed_s()) + " at " +
                           std::to_string(static_cast<int>(100.0 * last_fraction_)) + "% of the run";
    switch (kind_) {
      case Kind::limit:
        return failure(db::FailureClass::timeout,
                       "wall-time limit " + seconds_text(*ctx_.time_limit_s) + " exceeded" + at);
      case Kind::probe:
        if (request_.kind == StopRequest::Kind::timeout) return failure(db::FailureClass::timeout, request_.reason + at);
        return AttemptStopped{request_.kind};
      case Kind::none: break;
    }
    return std::nullopt;
  }

 private:
  enum class Kind { none, limit, probe };
  const AttemptContext& ctx_;
  double start_s_ = 0.0;
  Kind kind_ = Kind::none;
  StopRequest request_;
  double last_fraction_ = 0.0;
};

std::optional<AttemptFailure> parse_for_attempt(std::string_view scene_json, solver::Scene& scene) {
  try {
    scene = parse_scene_text(scene_json);
  } catch (const std::bad_alloc&) {
    return failure(db::FailureClass::out_of_memory, "out of memory while parsing the scene");
  } catch (const std::exception& e) {
    return failure(db::FailureClass::invalid_scene, e.what());
  }
  return std::nullopt;
}

// ctx.run(scene, hooks) into `result` unless the watch already stopped (a stopped pilot); every
// exception a classified failure.
std::optional<AttemptFailure> run_for_attempt(const AttemptContext& ctx, const solver::Scene& scene,
                                              const solver::RunHooks& hooks, const Watch& watch,
                                              solver::RunResult& result) {
  try {
    if (watch.stopped()) {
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
  return std::nullopt;
}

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
  Watch watch(ctx);
  solver::Scene scene;
  if (std::optional<AttemptFailure> f = parse_for_attempt(scene_json, scene)) return *f;
  solver::RunHooks hooks = watch.hooks();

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
      if (!watch.stopped()) {
        AttemptFailure f = failure(db::FailureClass::error, std::string("resolution failed: ") + e.what());
        f.retryable = false;  // the same scene and study fail the same way again
        return f;
      }
    }
  }
  if (ctx.bed != nullptr && !watch.stopped()) {
    try {
      scene = with_shared_bed(scene, *ctx.bed);
    } catch (const std::bad_alloc&) {
      return failure(db::FailureClass::out_of_memory, "out of memory while restoring the shared bed");
    } catch (const std::exception& e) {
      AttemptFailure f = failure(db::FailureClass::error, e.what());
      f.retryable = false;  // the stored bed stays what it is
      return f;
    }
  }

  solver::RunResult result;
  if (std::optional<AttemptFailure> f = run_for_attempt(ctx, scene, hooks, watch, result)) return *f;
  if (std::optional<AttemptOutcome> stop = watch.outcome(result)) return *stop;
  if (result.stop_reason == solver::StopReason::unstable) {
    return failure(db::FailureClass::unstable, instability_message(result));
  }
  if (result.stop_reason == solver::StopReason::stopped_by_hook) {
    return failure(db::FailureClass::error, "run stopped without a stop request");
  }
  return AttemptRun{std::move(result), std::move(resolution), watch.elapsed_s()};
}

SettleOutcome run_settle_attempt(std::string_view scene_json, const AttemptContext& ctx) {
  Watch watch(ctx);
  solver::Scene scene;
  if (std::optional<AttemptFailure> f = parse_for_attempt(scene_json, scene)) return *f;
  if (const std::vector<solver::Problem> p = shared_settle_problems(scene); !p.empty()) {
    return failure(db::FailureClass::invalid_scene, p.front().pointer + ": " + p.front().message);
  }
  // The bed is taken when settling ends (on_state at save_state_at_s = 0); the run is then stopped at
  // the next progress call, one vibrated step later (progress every step: the probe is cheap).
  std::optional<solver::SavedState> bed;
  solver::RunHooks hooks = watch.hooks();
  hooks.progress_every_steps = 1;
  hooks.save_state_at_s = 0.0;
  hooks.on_state = [&bed](const solver::SavedState& s) { bed = s; };
  const auto probe = hooks.on_progress;
  hooks.on_progress = [&bed, probe](const solver::Progress& p) { return !bed && probe(p); };

  solver::RunResult result;
  if (std::optional<AttemptFailure> f = run_for_attempt(ctx, scene, hooks, watch, result)) return *f;
  if (std::optional<AttemptOutcome> stop = watch.outcome(result)) {
    return std::visit(
        [](auto& o) -> SettleOutcome {
          using T = std::decay_t<decltype(o)>;
          if constexpr (std::is_same_v<T, AttemptRun>) {
            return AttemptFailure{db::FailureClass::error, "the settle ended without its result", true};
          } else {
            return o;
          }
        },
        *stop);
  }
  if (result.stop_reason == solver::StopReason::unstable) {
    return failure(db::FailureClass::unstable, "during the settle: " + instability_message(result));
  }
  if (!bed) return AttemptFailure{db::FailureClass::error, "the settle ended without a bed", false};
  try {
    if (std::optional<std::string> why = unshareable_bed(scene, *bed)) {
      return AttemptFailure{db::FailureClass::error, *why, false};
    }
  } catch (const std::bad_alloc&) {
    return failure(db::FailureClass::out_of_memory, "out of memory while checking the bed");
  }
  SettleRun run;
  {
    std::ostringstream text;
    solver::write_saved_state(*bed, text);
    run.text = text.str();
  }
  run.wall_s = result.diagnostics.settle_wall_s;
  run.cpu_s = result.diagnostics.settle_cpu_s;
  run.steps = result.diagnostics.settle_steps;
  return run;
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
