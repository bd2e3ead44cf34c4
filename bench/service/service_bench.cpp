// Service benchmark (not a test). Usage: service_bench [n_jobs=1000] [n_submit=10000] [n_rep=3] [n_fit=10]
//  1. submit: jobs::submit_sweep of an n_submit-case sweep (100-point linspace axis x seeds) into a
//     fresh file DB: parse, expand + validate every case, canonical JSON + SHA-256 case keys, one
//     insert transaction. Target < 2 s for 10 000 cases.
//  2. queue overhead per job, worker path WITHOUT fitting (WorkerOptions::fit_after_run = false):
//     Worker::run_loop over n_jobs jobs whose run function returns a precomputed typical result
//     (3 classes x 301 samples = 3 s at 10 ms output, 600 passages) after a 1 ms sleep that makes
//     the job heartbeat once, as a real run does; the sleep is subtracted. What is timed is claim +
//     scene parse + heartbeat + convert + db::complete. Target < 1 ms per job.
//  3. db only: db::claim_next and db::complete alone, per call, on the same record.
//  4. fitting stage, reported separately: the same worker path with fit_after_run = true on n_fit
//     jobs (the sweep fits every registered model, "fit_models" absent = all), with the fit time
//     the worker measures per job (JobReport::fit_wall_time_s). The curves are the bench's
//     synthetic ones, so this shows the order of magnitude of the stage, not its DEM-curve cost.
// Each part runs n_rep times on fresh database files. Per-job medians use the time between
// consecutive jobs' reports (one claim + one job each); means are total time / jobs (they include
// the WAL checkpoints that land on about one job in 25). Printed: the median over repetitions.
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "db/job_queue.h"
#include "db/migrations.h"
#include "db/sqlite.h"
#include "jobs/io/clock.h"
#include "jobs/documents/convert.h"
#include "jobs/documents/example_scene.h"
#include "jobs/execution/submit.h"
#include "jobs/execution/worker.h"
#include "tests/support/class_summary.h"

namespace sb = sievebench;

namespace {

using sb::testing::sphere_class;

using SteadyClock = std::chrono::steady_clock;

double since(SteadyClock::time_point t0) { return std::chrono::duration<double>(SteadyClock::now() - t0).count(); }

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

sb::solver::RunResult typical_result() {
  sb::solver::RunResult r;
  r.classes = {sphere_class("fines", 0.003, 3.5e-5, 400, 0.014), sphere_class("near", 0.0045, 1.2e-4, 200, 0.024),
               sphere_class("over", 0.007, 4.5e-4, 100, 0.045)};
  int passed = 0;
  for (int i = 0; i <= 300; ++i) {
    sb::solver::ResidualSample s;
    s.t_s = 0.01 * i;
    const int fines = 400 - std::min(400, 2 * i), near = 200 - std::min(200, 2 * i / 3);
    s.count = {fines, near, 100};
    s.mass_kg = {fines * 3.5e-5, near * 1.2e-4, 100 * 4.5e-4};
    s.kinetic_energy_j = 1e-3;
    r.samples.push_back(s);
    for (; passed < (400 - fines) + (200 - near) && passed < 600; ++passed) {
      r.passages.push_back({passed, passed % 2, s.t_s});
    }
  }
  r.diagnostics.steps = 450000;
  return r;
}

std::string temp_dir() {
  std::string t = (std::filesystem::temp_directory_path() / "sievebench_bench_XXXXXX").string();
  if (!mkdtemp(t.data())) std::abort();
  return t;
}

struct WorkerRound {
  std::int64_t done = 0;
  double mean_s = 0;                   // (total - stand-in sleep) / done
  std::vector<double> per_job_s;       // between consecutive reports, minus that job's sleep
  std::vector<double> fit_s;           // JobReport::fit_wall_time_s
};

WorkerRound worker_round(const std::string& dir, const std::string& name, int n_jobs, bool fit,
                         const sb::solver::RunResult& result, const sb::jobs::Clock& clock) {
  const nlohmann::json sweep = {{"name", name}, {"base", sb::jobs::example_scene_json()}, {"replicates", n_jobs}};
  const std::string db_path = dir + "/" + name + ".db";
  sb::jobs::submit_sweep(sweep, dir, db_path, false, clock);
  sb::db::Connection c = sb::db::Connection::open(db_path);
  sb::jobs::WorkerOptions o;
  o.identity = sb::jobs::local_worker_info(::getpid());
  o.lease_s = 0.003;  // heartbeat every lease/3 = 1 ms: the 1 ms stand-in run heartbeats once
  o.fit_after_run = fit;
  double sleep_total_s = 0.0, sleep_job_s = 0.0;
  auto run = [&](const sb::solver::Scene&, const sb::solver::RunHooks& hooks) {
    const auto ts = SteadyClock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    sleep_job_s = since(ts);
    sleep_total_s += sleep_job_s;
    hooks.on_progress({});
    return result;
  };
  WorkerRound out;
  sb::jobs::Worker w(c, clock, run, o);
  const auto t0 = SteadyClock::now();
  auto last = t0;
  const auto sum = w.run_loop([&](const sb::jobs::JobReport& rep) {
    const auto now = SteadyClock::now();
    out.per_job_s.push_back(std::chrono::duration<double>(now - last).count() - sleep_job_s);
    if (fit) out.fit_s.push_back(rep.fit_wall_time_s);
    last = now;
  });
  out.done = sum.done;
  out.mean_s = (since(t0) - sleep_total_s) / static_cast<double>(std::max<std::int64_t>(1, sum.done));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const int n_jobs = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int n_submit = argc > 2 ? std::atoi(argv[2]) : 10000;
  const int n_rep = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  const int n_fit = argc > 4 ? std::max(1, std::atoi(argv[4])) : 10;
  const std::string dir = temp_dir();
  const sb::jobs::SystemClock clock;
  const sb::solver::RunResult result = typical_result();
  std::printf("%d repetitions; medians over them. Typical result: 3 classes x 301 samples, %zu passages\n", n_rep,
              result.passages.size());

  {
    std::vector<double> submit_s, resubmit_s;
    std::int64_t n_new = 0, n_again = 0;
    for (int r = 0; r < n_rep; ++r) {
      const nlohmann::json sweep = {{"name", "submit-bench"},
                                    {"base", sb::jobs::example_scene_json()},
                                    {"axes", {{{"path", "/motion/frequency_hz"},
                                               {"linspace", {{"start", 10}, {"stop", 40}, {"num", 100}}}}}},
                                    {"replicates", n_submit / 100}};
      const std::string db_path = dir + "/submit" + std::to_string(r) + ".db";
      auto t0 = SteadyClock::now();
      n_new = sb::jobs::submit_sweep(sweep, dir, db_path, false, clock).n_new;
      submit_s.push_back(since(t0));
      t0 = SteadyClock::now();
      n_again = sb::jobs::submit_sweep(sweep, dir, db_path, false, clock).n_new;
      resubmit_s.push_back(since(t0));
    }
    std::printf("submit %d cases: %.3f s (%lld new); resubmit %.3f s (%lld new)\n", n_submit, median(submit_s),
                static_cast<long long>(n_new), median(resubmit_s), static_cast<long long>(n_again));
  }

  {
    std::vector<double> med, avg;
    std::int64_t done = 0;
    for (int r = 0; r < n_rep; ++r) {
      const WorkerRound w = worker_round(dir, "queue" + std::to_string(r), n_jobs, false, result, clock);
      med.push_back(median(w.per_job_s));
      avg.push_back(w.mean_s);
      done = w.done;
    }
    std::printf("queue overhead, worker path without fitting (claim + parse + heartbeat + convert + complete), "
                "%lld jobs: median %.3f ms per job, mean %.3f ms per job\n",
                static_cast<long long>(done), 1e3 * median(med), 1e3 * median(avg));
  }

  {
    std::vector<double> claim_med, claim_mean, complete_med, complete_mean, claim_cpu, complete_cpu;
    int n = 0;
    for (int r = 0; r < n_rep; ++r) {
      const std::string db_path = dir + "/dbonly" + std::to_string(r) + ".db";
      const nlohmann::json sweep = {{"name", "db-only"}, {"base", sb::jobs::example_scene_json()}, {"replicates", n_jobs}};
      sb::jobs::submit_sweep(sweep, dir, db_path, false, clock);
      sb::db::Connection c = sb::db::Connection::open(db_path);
      const auto identity = sb::jobs::local_worker_info(::getpid());
      const auto rec = sb::jobs::to_run_record(result, {"k", 1, identity.worker_id, "dem"});
      std::vector<double> tc, tk, cc, ck;
      for (n = 0;; ++n) {
        auto t0 = SteadyClock::now();
        double c0 = thread_cpu_s();
        auto job = sb::db::claim_next(c, identity, 60.0, clock.now_s());
        tc.push_back(since(t0));
        cc.push_back(thread_cpu_s() - c0);
        if (!job) break;
        t0 = SteadyClock::now();
        c0 = thread_cpu_s();
        if (!sb::db::complete(c, job->id, job->attempt, identity.worker_id, rec, clock.now_s())) std::abort();
        tk.push_back(since(t0));
        ck.push_back(thread_cpu_s() - c0);
      }
      tc.pop_back();  // the final empty claim
      cc.pop_back();
      claim_med.push_back(median(tc));
      claim_mean.push_back(mean(tc));
      complete_med.push_back(median(tk));
      complete_mean.push_back(mean(tk));
      claim_cpu.push_back(median(cc));
      complete_cpu.push_back(median(ck));
    }
    std::printf("db only, %d jobs: claim_next median %.3f ms (cpu %.3f), mean %.3f ms; complete median %.3f ms "
                "(cpu %.3f), mean %.3f ms; claim + complete median %.3f ms, mean %.3f ms\n",
                n, 1e3 * median(claim_med), 1e3 * median(claim_cpu), 1e3 * median(claim_mean),
                1e3 * median(complete_med), 1e3 * median(complete_cpu), 1e3 * median(complete_mean),
                1e3 * (median(claim_med) + median(complete_med)), 1e3 * (median(claim_mean) + median(complete_mean)));
  }

  {
    std::vector<double> fit_med, job_med;
    std::int64_t done = 0;
    for (int r = 0; r < n_rep; ++r) {
      const WorkerRound w = worker_round(dir, "fit" + std::to_string(r), n_fit, true, result, clock);
      fit_med.push_back(median(w.fit_s));
      job_med.push_back(median(w.per_job_s));
      done = w.done;
    }
    std::printf("fitting stage (fit_after_run, all registered models, synthetic curves), %lld jobs: fit median "
                "%.1f ms per job; worker path with fitting median %.1f ms per job\n",
                static_cast<long long>(done), 1e3 * median(fit_med), 1e3 * median(job_med));
  }
  std::filesystem::remove_all(dir);
  return 0;
}
