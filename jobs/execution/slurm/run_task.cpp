#include "jobs/execution/slurm/run_task.h"

#include <chrono>
#include <type_traits>
#include <variant>

#include "jobs/documents/convert.h"
#include "jobs/execution/attempt.h"
#include "jobs/execution/slurm/failure_class.h"
#include "jobs/execution/slurm/manifest.h"
#include "jobs/execution/slurm/result_file.h"

namespace sievebench::jobs::slurm {
namespace {

// Monotonic seconds for the case limits (a wall-clock step on the node must not end a case).
class SteadyClock final : public Clock {
 public:
  double now_s() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
};

}  // namespace

int RunTaskSummary::exit_code() const { return timed_out ? kCleanTimeoutExitCode : 0; }

RunTaskSummary run_task(const std::filesystem::path& manifest_path, const RunTaskOptions& o) {
  const TaskManifest manifest = read_manifest(manifest_path);
  const std::filesystem::path dir = confined_result_dir(o.shared_dir, manifest.result_dir);
  RunTaskSummary sum;
  sum.cases = static_cast<int>(manifest.cases.size());
  auto warned = [&o] { return o.time_warning != nullptr && o.time_warning->load(); };
  const SteadyClock clock;
  ResolutionCache resolutions;  // the cases of this task share a pilot per scene family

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
    if (warned()) {
      sum.timed_out = true;
      break;
    }

    AttemptContext ctx;
    ctx.run = o.run;
    ctx.clock = &clock;
    ctx.time_limit_s = c.time_limit_s;
    ctx.progress_every_steps = o.progress_every_steps;
    ctx.resolutions = &resolutions;  // no database here: a stored study cannot be read (db_path empty)
    bool warning_stopped = false;
    ctx.stop = [&](const solver::Progress&) -> std::optional<StopRequest> {
      if (!warned()) return std::nullopt;
      warning_stopped = true;
      return StopRequest{StopRequest::Kind::timeout, "Slurm time-limit warning (SIGUSR1 from --signal)"};
    };
    const double start_s = clock.now_s();
    AttemptOutcome outcome = run_attempt(c.scene.dump(), ctx);
    std::visit(
        [&](auto& out) {
          using T = std::decay_t<decltype(out)>;
          if constexpr (std::is_same_v<T, AttemptRun>) {
            CaseResult r{c.case_key, c.attempt, c.job_id, o.git_hash, o.solver_name, std::move(out.result), {}};
            if (out.resolution) r.resolution = out.resolution->to_json();
            write_case_result(dir, r);
            ++sum.done;
            sum.messages.push_back(who + ": done in " + seconds_text(clock.now_s() - start_s));
          } else if constexpr (std::is_same_v<T, AttemptFailure>) {
            write_case_failure(dir, RecordedFailure{c.case_key, c.attempt, c.job_id, out.failure_class, out.message,
                                                    out.retryable});
            ++sum.failed;
            sum.messages.push_back(who + ": " + std::string(db::to_string(out.failure_class)) + ": " + out.message);
          } else {
            // The probe here only ever asks for a timeout, which run_attempt turns into a failure.
            static_assert(std::is_same_v<T, AttemptStopped>);
            (void)out;
            sum.messages.push_back(who + ": stopped");
          }
        },
        outcome);
    if (warning_stopped && std::holds_alternative<AttemptFailure>(outcome)) {
      sum.timed_out = true;
      break;
    }
  }
  return sum;
}

}  // namespace sievebench::jobs::slurm
