#include "jobs/execution/slurm/run_task.h"

#include <chrono>
#include <new>
#include <sstream>

#include "jobs/documents/convert.h"
#include "jobs/io/problem.h"
#include "jobs/documents/scene_json.h"
#include "jobs/execution/slurm/failure_class.h"
#include "jobs/execution/slurm/manifest.h"
#include "jobs/execution/slurm/result_file.h"

namespace sievebench::jobs::slurm {
namespace {

using SteadyClock = std::chrono::steady_clock;


enum class StopCause { none, case_limit, time_warning };

}  // namespace

int RunTaskSummary::exit_code() const { return timed_out ? kCleanTimeoutExitCode : 0; }

RunTaskSummary run_task(const std::filesystem::path& manifest_path, const RunTaskOptions& o) {
  const TaskManifest manifest = read_manifest(manifest_path);
  const std::filesystem::path dir = confined_result_dir(o.shared_dir, manifest.result_dir);
  RunTaskSummary sum;
  sum.cases = static_cast<int>(manifest.cases.size());
  auto warned = [&o] { return o.time_warning != nullptr && o.time_warning->load(); };

  for (const ManifestCase& c : manifest.cases) {
    const std::string who = "case " + c.case_key.substr(0, 12) + " (job " + std::to_string(c.job_id) + " attempt " +
                            std::to_string(c.attempt) + ")";
    if (sum.timed_out) break;
    const ResultRead existing = read_case_result(dir, c.case_key, c.attempt);
    if (existing.status == ResultStatus::ok || existing.status == ResultStatus::recorded_failure) {
      ++sum.skipped;
      sum.messages.push_back(who + ": already recorded (" + std::string(to_string(existing.status)) + ")");
      continue;
    }
    auto record_failure = [&](FailureClass cls, const std::string& message) {
      write_case_failure(dir, RecordedFailure{c.case_key, c.attempt, c.job_id, cls, message});
      ++sum.failed;
      sum.messages.push_back(who + ": " + std::string(to_string(cls)) + ": " + message);
    };
    if (warned()) {
      sum.timed_out = true;
      break;
    }

    solver::Scene scene;
    try {
      scene = parse_scene(c.scene);
    } catch (const std::bad_alloc&) {
      record_failure(FailureClass::out_of_memory, "out of memory while parsing the scene");
      continue;
    } catch (const std::exception& e) {
      record_failure(FailureClass::invalid_scene, e.what());
      continue;
    }

    const auto start = SteadyClock::now();
    auto elapsed_s = [&start] { return std::chrono::duration<double>(SteadyClock::now() - start).count(); };
    StopCause cause = StopCause::none;
    double last_fraction = 0.0;
    solver::RunHooks hooks;
    hooks.progress_every_steps = o.progress_every_steps;
    hooks.on_progress = [&](const solver::Progress& p) {
      last_fraction = p.fraction;
      if (warned()) {
        cause = StopCause::time_warning;
        return false;
      }
      if (elapsed_s() > c.time_limit_s) {
        cause = StopCause::case_limit;
        return false;
      }
      return true;
    };

    solver::RunResult result;
    try {
      result = o.run(scene, hooks);
    } catch (const solver::SceneError& e) {
      std::string msg = e.what();
      for (const auto& p : e.problems()) msg += "\n" + p.pointer + ": " + p.message;
      record_failure(FailureClass::invalid_scene, msg);
      continue;
    } catch (const std::bad_alloc&) {
      record_failure(FailureClass::out_of_memory, "out of memory (std::bad_alloc) in the run");
      continue;
    } catch (const std::exception& e) {
      record_failure(FailureClass::error, std::string("run failed: ") + e.what());
      continue;
    }
    if (result.stop_reason != solver::StopReason::stopped_by_hook) cause = StopCause::none;
    const int percent = static_cast<int>(100.0 * last_fraction);
    if (cause == StopCause::time_warning) {
      record_failure(FailureClass::timeout, "Slurm time-limit warning (SIGUSR1 from --signal) after " +
                                                seconds_text(elapsed_s()) + " at " + std::to_string(percent) +
                                                "% of the run");
      sum.timed_out = true;
      break;
    }
    if (cause == StopCause::case_limit) {
      record_failure(FailureClass::timeout, "wall-time limit " + seconds_text(c.time_limit_s) + " exceeded after " +
                                                seconds_text(elapsed_s()) + " at " + std::to_string(percent) +
                                                "% of the run");
      continue;
    }
    if (result.stop_reason == solver::StopReason::unstable) {
      record_failure(FailureClass::unstable, instability_message(result));
      continue;
    }
    if (result.stop_reason == solver::StopReason::stopped_by_hook) {
      record_failure(FailureClass::error, "run stopped without a request from the task");
      continue;
    }
    write_case_result(dir, CaseResult{c.case_key, c.attempt, c.job_id, o.git_hash, o.solver_name, std::move(result)});
    ++sum.done;
    sum.messages.push_back(who + ": done in " + seconds_text(elapsed_s()));
  }
  return sum;
}

}  // namespace sievebench::jobs::slurm
