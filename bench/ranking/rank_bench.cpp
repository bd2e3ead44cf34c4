// Benchmark (not a test): `sievebench rank` (jobs::benchmark) on N stored runs. A scratch database
// gets n_points operating points x n_seeds seeds of a 3-class run (fines and near-size pass, oversize
// stays; 101 samples each, binomial passage noise from Weibull passage times) and, per run, one fit
// row per (curve, model) for 6 single-curve models plus the joint gaudin_trials, with parameters
// near the truth (the benchmark evaluates every stored curve; how the parameters were obtained does
// not change its cost). Then jobs::benchmark runs `repeats` times; prints the median wall time.
//
// Usage: rank_bench [DB_PATH] [n_points=250] [n_seeds=4] [repeats=5]   (an existing DB_PATH filled by
// an earlier call is reused as it is). Times with the breakdown by frequency off and on.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/migrations.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "fitting/model_registry.h"
#include "jobs/analysis/fit_stage.h"
#include "jobs/analysis/ranking.h"

using namespace sievebench;

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "rank_bench.db";
  const int n_points = argc > 2 ? std::stoi(argv[2]) : 250;
  const int n_seeds = argc > 3 ? std::stoi(argv[3]) : 4;
  const int repeats = argc > 4 ? std::stoi(argv[4]) : 5;
  const bool reuse = std::filesystem::exists(path);  // a database this program filled before
  db::Connection c = db::Connection::open(path);
  db::migrate(c);
  const auto t_fill = std::chrono::steady_clock::now();

  db::SweepSpec spec;
  spec.name = "rank-bench";
  spec.spec_json = "{}";
  spec.spec_sha = "bench";
  std::vector<db::NewJob> jobs;
  for (int p = 0; p < n_points; ++p)
    for (int s = 0; s < n_seeds; ++s) {
      nlohmann::json scene = {{"deck", {{"surface", {{"type", "punched_plate"}, {"aperture_m", 0.005}, {"bar_width_m", 0.001}}}}},
                              {"motion", {{"frequency_hz", 15 + p}}},
                              {"run", {{"seed", s}}}};
      db::NewJob j;
      j.case_key = "p" + std::to_string(p) + "s" + std::to_string(s);
      j.params_json = scene.dump();
      j.axes_json = nlohmann::json{{"/motion/frequency_hz", 15 + p}}.dump();
      j.seed = s;
      jobs.push_back(j);
    }
  if (!reuse) db::insert_sweep(c, spec, jobs, 1000.0);
  db::WorkerInfo w;
  w.worker_id = "bench";
  w.backend = "local";
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<double> d_m{0.003, 0.0045, 0.007};
  const std::vector<int> n0{600, 200, 50};
  const std::vector<std::string> models{"first_order", "first_order_residue", "weibull", "nth_order",
                                        "two_population", "power_law", "gaudin_trials"};
  for (std::size_t i = 0; i < (reuse ? 0 : jobs.size()); ++i) {
    const auto claimed = db::claim_next(c, w, 600.0, 1001.0);
    if (!claimed) return 1;
    const double speed = 1.0 + 0.02 * static_cast<double>(i / static_cast<std::size_t>(n_seeds));
    db::RunRecord r;
    r.solver_version = "bench";
    r.git_hash = "bench";
    std::vector<std::vector<double>> life(3);
    for (int k = 0; k < 3; ++k) {
      r.classes.push_back({"c" + std::to_string(k), d_m[k], 1e-4, n0[k], n0[k] * 1e-4});
      for (int q = 0; q < n0[k]; ++q) {
        const double tau = k == 0 ? 0.5 / speed : k == 1 ? 2.0 / speed : 1e9;
        life[k].push_back(tau * std::pow(-std::log(1.0 - u(rng)), 1.0 / 0.8));
      }
    }
    for (int t = 0; t <= 100; ++t) {
      db::SampleRecord s;
      s.t_s = 0.02 * t;
      for (int k = 0; k < 3; ++k) {
        const int left = static_cast<int>(std::count_if(life[k].begin(), life[k].end(), [&](double x) { return x > s.t_s; }));
        s.count.push_back(left);
        s.mass_kg.push_back(left * 1e-4);
      }
      r.samples.push_back(s);
    }
    const auto run = db::complete(c, claimed->id, claimed->attempt, w.worker_id, r, 1002.0);
    if (!run) return 1;
    // Fit rows near the truth for the two passing classes and the undersize (scope -1).
    for (const std::string& m : models) {
      const fitting::ModelInfo& info = fitting::find_model(m);
      for (int scope : {0, 1, -1}) {
        if (info.joint && scope != -1) continue;
        fitting::FitResult f;
        f.model = m;
        f.status = fitting::FitStatus::ok;
        f.param_names = info.param_names;
        for (double v : info.example_params) f.params.push_back(v * (1.0 + 0.05 * (u(rng) - 0.5)));
        f.std_errors.assign(f.params.size(), 0.01);
        f.rmse = 0.01;
        f.aicc = -500.0 + u(rng);
        f.n_points = 101;
        f.n_params = info.n_params;
        f.window_limited = info.windowed;
        db::upsert_fit(c, jobs::to_fit_record(f, *run, scope, 1003.0));
      }
    }
  }
  const double fill_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_fill).count();
  c = db::Connection::open(path, db::OpenMode::read_only);
  jobs::BenchmarkReport rep;
  for (const bool breakdown : {false, true}) {
    std::vector<double> wall, cpu;
    jobs::BenchmarkOptions o;
    o.breakdown = breakdown;
    for (int i = 0; i < repeats; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      rep = jobs::benchmark(c, o);
      cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    std::printf("runs %d (points %d x seeds %d), blocks %d, models %zu; filled in %.1f s%s\n", rep.overall.n_runs,
                rep.overall.n_points, rep.overall.n_seeds, rep.overall.n_blocks, rep.overall.models.size(), fill_s,
                reuse ? " (reused)" : "");
    std::printf("jobs::benchmark, breakdown %s (%zu values): median wall %.3f s (min %.3f, max %.3f), median CPU %.3f s over %d\n",
                breakdown ? "on" : "off", rep.by_parameter.size(), wall[wall.size() / 2], wall.front(), wall.back(),
                cpu[cpu.size() / 2], repeats);
  }
  return 0;
}
