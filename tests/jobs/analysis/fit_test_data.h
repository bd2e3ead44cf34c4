// Synthetic stored runs for the fitting-stage tests: a sweep with jobs on a temp-file database and
// runs whose class masses follow a known R(t), written through the real queue (claim + complete).
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/job_queue.h"
#include "db/records.h"
#include "db/sweep_store.h"
#include "tests/db/temp_db.h"

namespace sievebench::jobs::testing {

struct SyntheticClass {
  std::string name;
  double diameter_m = 0.0;
  double initial_mass_kg = 0.0;
  std::function<double(double)> r;  // residual fraction R(t_s)
};

// Samples every dt_s over [0, t_end_s] (n = t_end/dt + 1); mass = m0 (R(t) + noise), noise i.i.d.
// Gaussian with standard deviation noise_fraction (of W0), clipped at 0; counts = round(mass / m_p)
// with 1 g particles.
inline db::RunRecord synthetic_run(const std::vector<SyntheticClass>& classes, double t_end_s, int n_samples,
                                   double noise_fraction, unsigned seed) {
  constexpr double kParticleMassKg = 1e-3;
  db::RunRecord r;
  r.solver_version = "test+synthetic";
  r.git_hash = "test";
  for (const auto& c : classes) {
    r.classes.push_back({c.name, c.diameter_m, kParticleMassKg,
                         static_cast<int>(std::lround(c.initial_mass_kg / kParticleMassKg)), c.initial_mass_kg});
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_fraction);
  for (int i = 0; i < n_samples; ++i) {
    db::SampleRecord s;
    s.t_s = t_end_s * i / (n_samples - 1);
    for (const auto& c : classes) {
      const double e = i == 0 ? 0.0 : noise(rng);
      const double m = std::max(0.0, c.initial_mass_kg * (c.r(s.t_s) + e));
      s.mass_kg.push_back(m);
      s.count.push_back(static_cast<int>(std::lround(m / kParticleMassKg)));
    }
    r.samples.push_back(s);
  }
  return r;
}

// One sieve interval of a synthetic run: the share of class `size_class` in [lower_m, upper_m) with
// initial mass initial_mass_kg (0: an empty interval) following R(t_s).
struct SyntheticInterval {
  int size_class = 0;
  double lower_m = 0.0, upper_m = 0.0;
  double initial_mass_kg = 0.0;
  std::function<double(double)> r;
};

// Noise-free run of classes made of sieve intervals: interval mass m0 R(t) exactly, counts
// round(mass / 1 g); each class's mass and count are the sums of its intervals (in interval order,
// so they add up as db::validate_run_record demands). `classes` gives name and reference diameter.
inline db::RunRecord synthetic_interval_run(const std::vector<std::pair<std::string, double>>& classes,
                                            const std::vector<SyntheticInterval>& intervals, double t_end_s,
                                            int n_samples) {
  constexpr double kParticleMassKg = 1e-3;
  db::RunRecord r;
  r.solver_version = "test+synthetic";
  r.git_hash = "test";
  for (const auto& [name, d] : classes) r.classes.push_back({name, d, kParticleMassKg, 0, 0.0});
  for (const auto& iv : intervals) r.intervals.push_back({iv.size_class, iv.lower_m, iv.upper_m, 0, 0.0});
  for (int i = 0; i < n_samples; ++i) {
    db::SampleRecord s;
    s.t_s = t_end_s * i / (n_samples - 1);
    s.mass_kg.assign(classes.size(), 0.0);
    s.count.assign(classes.size(), 0);
    for (const auto& iv : intervals) {
      const double m = iv.initial_mass_kg > 0 ? iv.initial_mass_kg * iv.r(s.t_s) : 0.0;
      const int n = static_cast<int>(std::lround(m / kParticleMassKg));
      s.interval_mass_kg.push_back(m);
      s.interval_count.push_back(n);
      s.mass_kg[static_cast<std::size_t>(iv.size_class)] += m;
      s.count[static_cast<std::size_t>(iv.size_class)] += n;
    }
    r.samples.push_back(s);
  }
  for (std::size_t j = 0; j < intervals.size(); ++j) {
    r.intervals[j].initial_mass_kg = r.samples.front().interval_mass_kg[j];
    r.intervals[j].initial_count = r.samples.front().interval_count[j];
  }
  for (std::size_t k = 0; k < classes.size(); ++k) {
    r.classes[k].initial_mass_kg = r.samples.front().mass_kg[k];
    r.classes[k].initial_count = r.samples.front().count[k];
  }
  return r;
}

// Scene JSON with the keys the fitting stage reads (deck surface) and v_runs extracts.
inline std::string scene_with_deck(double aperture_m, double bar_width_m, double frequency_hz = 25.0) {
  nlohmann::json j = nlohmann::json::parse(db::testing::scene_json(frequency_hz, 0.002, aperture_m));
  j["deck"]["surface"]["bar_width_m"] = bar_width_m;
  return j.dump();
}

struct StoredJob {
  std::string params_json;
  std::string axes_json = "{}";
  db::RunRecord run;
};

// One sweep with the jobs, each claimed and completed with its run. Returns the run ids in order.
inline std::vector<db::RunId> store_sweep(db::Connection& c, const std::string& sweep_name,
                                          const std::string& fit_models_json, const std::vector<StoredJob>& jobs) {
  db::SweepSpec spec = db::testing::make_sweep(sweep_name);
  spec.fit_models_json = fit_models_json;
  std::vector<db::NewJob> new_jobs;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    db::NewJob j;
    j.case_key = sweep_name + "-case" + std::to_string(i);
    j.params_json = jobs[i].params_json;
    j.axes_json = jobs[i].axes_json;
    j.seed = static_cast<std::int64_t>(i);
    new_jobs.push_back(j);
  }
  db::insert_sweep(c, spec, new_jobs, 1000.0);
  std::vector<db::RunId> runs(jobs.size());
  const db::WorkerInfo w = db::testing::worker("w1");
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto claimed = db::claim_next(c, w, 60.0, 1001.0);
    if (!claimed) throw std::runtime_error("store_sweep: nothing to claim");
    std::size_t k = 0;
    while (k < new_jobs.size() && new_jobs[k].case_key != claimed->case_key) ++k;
    const auto run = db::complete(c, claimed->id, claimed->attempt, w.worker_id, jobs.at(k).run, 1002.0);
    if (!run) throw std::runtime_error("store_sweep: complete refused");
    runs[k] = *run;
  }
  return runs;
}

}  // namespace sievebench::jobs::testing
