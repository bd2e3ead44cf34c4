// Queue overhead benchmark (not a test): submit time of N jobs, and per-job claim / heartbeat /
// complete time for a typical run record (3 classes x 301 samples = 3 s at 10 ms output, 600
// passage events), on a fresh temp-file DB. Usage: sievebench_db_queue_bench [n_jobs] [n_cycle]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "db/job_queue.h"
#include "db/migrations.h"
#include "db/sweep_store.h"
#include "tests/db/temp_db.h"

namespace db = sievebench::db;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ~1.3 kB, the size of a canonical scene JSON with three classes.
std::string scene(int i) {
  std::string s = db::testing::scene_json(20.0 + i % 50);
  s.pop_back();
  s += R"(,"material":{"particle_particle":{"restitution":0.5,"friction":0.5,"rolling_friction":0.01,)"
       R"("collision_time_s":1e-4,"tangential_stiffness_ratio":0.2857},"particle_wall":{"restitution":0.5,)"
       R"("friction":0.5,"rolling_friction":0.01,"collision_time_s":1e-4,"tangential_stiffness_ratio":0.2857}},)"
       R"("classes":[{"name":"fines","diameter_m":0.003,"count":400},{"name":"near","diameter_m":0.0045,"count":200},)"
       R"({"name":"coarse","diameter_m":0.008,"count":100}],"case":)" + std::to_string(i) + "}";
  return s;
}

db::RunRecord typical_run() {
  db::RunRecord r;
  r.solver_version = "0.1.0";
  r.git_hash = "0123456789abcdef";
  r.classes = {{"fines", 0.003, 3.5e-5, 400, 0.014}, {"near", 0.0045, 1.2e-4, 200, 0.024},
               {"coarse", 0.008, 6.7e-4, 100, 0.067}};
  for (int i = 0; i <= 300; ++i) {
    db::SampleRecord s;
    s.t_s = 0.01 * i;
    s.mass_kg = {0.014 * (1 - i / 400.0), 0.024 * (1 - i / 800.0), 0.067};
    s.count = {400 - i, 200 - i / 2, 100};
    s.kinetic_energy_j = 1e-3;
    r.samples.push_back(s);
  }
  for (int p = 0; p < 600; ++p) r.passages.push_back({p, p % 2, 0.005 * p, 3});
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int n_jobs = argc > 1 ? std::atoi(argv[1]) : 10000;
  const int n_cycle = argc > 2 ? std::atoi(argv[2]) : 1000;
  db::testing::TempDb tmp;
  db::Connection c = tmp.open_migrated();
  if (const char* extra = std::getenv("BENCH_PRAGMAS")) c.exec(extra);  // e.g. "PRAGMA synchronous=OFF"

  std::vector<db::NewJob> jobs;
  for (int i = 0; i < n_jobs; ++i) {
    db::NewJob j;
    j.case_key = "case-" + std::to_string(i);
    j.params_json = scene(i);
    j.axes_json = R"({"/motion/frequency_hz":)" + std::to_string(20 + i % 50) + "}";
    j.seed = i;
    jobs.push_back(std::move(j));
  }
  auto t0 = std::chrono::steady_clock::now();
  const auto sub = db::insert_sweep(c, db::testing::make_sweep("bench"), jobs, 1.0);
  const double t_submit = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const auto resub = db::insert_sweep(c, db::testing::make_sweep("bench"), jobs, 2.0);
  const double t_resubmit = seconds_since(t0);

  const db::RunRecord run = typical_run();
  const db::RunRecord small = db::testing::make_run(2, 0);
  const db::WorkerInfo w = db::testing::worker("bench");
  double t_claim = 0, t_heartbeat = 0, t_complete = 0, t_complete_small = 0;
  int n_typical = 0, n_small = 0;
  for (int i = 0; i < n_cycle && i < n_jobs; ++i) {
    const double now = 10.0 + i;
    t0 = std::chrono::steady_clock::now();
    const auto j = db::claim_next(c, w, 60.0, now);
    t_claim += seconds_since(t0);
    if (!j) break;
    t0 = std::chrono::steady_clock::now();
    db::heartbeat(c, j->id, j->attempt, w.worker_id, 60.0, 0.5, now);
    t_heartbeat += seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    const bool typical = i % 2 == 0;
    db::complete(c, j->id, j->attempt, w.worker_id, typical ? run : small, now);
    (typical ? t_complete : t_complete_small) += seconds_since(t0);
    (typical ? n_typical : n_small) += 1;
  }
  const int n = n_typical + n_small;
  std::printf("submit %d jobs (one transaction): %.3f s (%.1f us/job), new=%lld\n", n_jobs, t_submit,
              1e6 * t_submit / n_jobs, static_cast<long long>(sub.n_new));
  std::printf("resubmit same %d jobs: %.3f s, new=%lld existing=%lld\n", n_jobs, t_resubmit,
              static_cast<long long>(resub.n_new), static_cast<long long>(resub.n_existing));
  std::printf("claim_next (queue of %d): %.1f us/job over %d\n", n_jobs, 1e6 * t_claim / n, n);
  std::printf("heartbeat: %.1f us\n", 1e6 * t_heartbeat / n);
  std::printf("complete typical run (3 classes x 301 samples, 600 passages): %.1f us\n",
              1e6 * t_complete / n_typical);
  std::printf("complete small run (2 classes x 2 samples): %.1f us\n", 1e6 * t_complete_small / n_small);
  std::printf("claim + heartbeat + complete typical: %.1f us/job\n",
              1e6 * (t_claim / n + t_heartbeat / n + t_complete / n_typical));
  return 0;
}
