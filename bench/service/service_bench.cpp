// Service benchmark (not a test). Usage: service_bench [n_jobs=1000] [n_submit=10000]
//  1. submit: jobs::submit_sweep of an n_submit-case sweep (100-point linspace axis x seeds) into a
//     fresh file DB: parse, expand + validate every case, canonical JSON + SHA-256 case keys, one
//     insert transaction. Target < 2 s for 10 000 cases.
//  2. queue overhead per job: Worker::run_loop over n_jobs jobs whose run function returns a
//     precomputed typical result at once (3 classes x 301 samples = 3 s at 10 ms output, 600
//     passages), so the time measured is claim + scene parse + heartbeat + convert + db::complete.
//     Target < 1 ms per job. Also shown: claim_next alone and complete alone.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "db/job_queue.h"
#include "db/migrations.h"
#include "db/sqlite.h"
#include "jobs/clock.h"
#include "jobs/convert.h"
#include "jobs/example_scene.h"
#include "jobs/submit.h"
#include "jobs/worker.h"

namespace sb = sievebench;

namespace {

sb::solver::ClassSummary sphere_class(const std::string& name, double d_m, double m_kg, int n, double m0_kg) {
  sb::solver::ClassSummary c;
  c.name = name;
  c.diameter_m = c.sieve_diameter_m = c.volume_equivalent_diameter_m = d_m;
  c.particle_mass_kg = m_kg;
  c.initial_count = n;
  c.initial_mass_kg = m0_kg;
  return c;
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

sb::solver::RunResult typical_result() {
  sb::solver::RunResult r;
  r.classes = {sphere_class("fines", 0.003, 3.5e-5, 400, 0.014), sphere_class("near", 0.0045, 1.2e-4, 200, 0.024),
               sphere_class("over", 0.007, 4.5e-4, 100, 0.045)};
  int passed = 0;
  for (int i = 0; i <= 300; ++i) {
    sb::solver::ResidualSample s;
    s.t_s = 0.01 * i;
    const int fines = 400 - std::min(400, 2 * i), near = 200 - std::min(200, i / 3);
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

}  // namespace

int main(int argc, char** argv) {
  const int n_jobs = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int n_submit = argc > 2 ? std::atoi(argv[2]) : 10000;
  const std::string dir = temp_dir();
  const sb::jobs::SystemClock clock;

  {
    nlohmann::json sweep = {{"name", "submit-bench"},
                            {"base", sb::jobs::example_scene_json()},
                            {"axes", {{{"path", "/motion/frequency_hz"},
                                       {"linspace", {{"start", 10}, {"stop", 40}, {"num", 100}}}}}},
                            {"replicates", n_submit / 100}};
    const auto t0 = std::chrono::steady_clock::now();
    const auto rep = sb::jobs::submit_sweep(sweep, dir, dir + "/submit.db", false, clock);
    const double s = since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    const auto again = sb::jobs::submit_sweep(sweep, dir, dir + "/submit.db", false, clock);
    std::printf("submit: %lld cases in %.3f s (%lld new); resubmit %.3f s (%lld new)\n",
                static_cast<long long>(rep.n_jobs), s, static_cast<long long>(rep.n_new), since(t1),
                static_cast<long long>(again.n_new));
  }

  {
    nlohmann::json sweep = {{"name", "queue-bench"},
                            {"base", sb::jobs::example_scene_json()},
                            {"replicates", n_jobs}};
    const std::string db_path = dir + "/queue.db";
    sb::jobs::submit_sweep(sweep, dir, db_path, false, clock);
    sb::db::Connection c = sb::db::Connection::open(db_path);
    const sb::solver::RunResult result = typical_result();
    sb::jobs::WorkerOptions o;
    o.identity = sb::jobs::local_worker_info(::getpid());
    o.lease_s = 0.003;  // lease/3 = 1 ms: every job heartbeats once, as a real run does
    double sleep_s = 0.0;  // time spent in the stand-in run itself, excluded from the overhead
    auto run = [&](const sb::solver::Scene&, const sb::solver::RunHooks& hooks) {
      const auto ts = std::chrono::steady_clock::now();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      sleep_s += since(ts);
      hooks.on_progress({});
      return result;
    };
    sb::jobs::Worker w(c, clock, run, o);
    const auto t0 = std::chrono::steady_clock::now();
    const auto sum = w.run_loop();
    const double s = since(t0) - sleep_s;
    std::printf("worker path: %lld jobs done, %.3f ms per job (claim + parse + heartbeat + convert + complete; "
                "3 classes x 301 samples, 600 passages)\n",
                static_cast<long long>(sum.done), 1e3 * s / static_cast<double>(sum.done));

    sb::db::Connection c2 = sb::db::Connection::open(dir + "/queue2.db");
    sb::db::migrate(c2);
    sb::jobs::submit_sweep(sweep, dir, dir + "/queue2.db", false, clock);
    const auto rec = sb::jobs::to_run_record(result, {"k", 1, o.identity.worker_id, "dem"});
    double claim_s = 0, complete_s = 0;
    int n = 0;
    for (;; ++n) {
      auto tc = std::chrono::steady_clock::now();
      auto job = sb::db::claim_next(c2, o.identity, 60.0, clock.now_s());
      claim_s += since(tc);
      if (!job) break;
      tc = std::chrono::steady_clock::now();
      sb::db::complete(c2, job->id, job->attempt, o.identity.worker_id, rec, clock.now_s());
      complete_s += since(tc);
    }
    std::printf("db only: claim_next %.3f ms, complete %.3f ms per job (%d jobs)\n", 1e3 * claim_s / n,
                1e3 * complete_s / n, n);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
