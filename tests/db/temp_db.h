// Per-test temporary database file (own directory, removed with its -wal/-shm on destruction) and
// small builders for sweeps, jobs and run records used by the db tests.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/migrations.h"
#include "db/records.h"
#include "db/sqlite.h"

namespace sievebench::db::testing {

class TempDb {
 public:
  TempDb() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sievebench_db_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
    path_ = dir_ + "/test.sqlite";
  }
  TempDb(const TempDb&) = delete;
  TempDb& operator=(const TempDb&) = delete;
  ~TempDb() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const std::string& path() const { return path_; }
  const std::string& dir() const { return dir_; }
  Connection open(OpenMode mode = OpenMode::read_write) const { return Connection::open(path_, mode); }
  Connection open_migrated() const {
    Connection c = Connection::open(path_);
    migrate(c);
    return c;
  }

 private:
  std::string dir_, path_;
};

// A minimal scene-like JSON with the keys the v_runs view extracts (layout of jobs/scene_json).
inline std::string scene_json(double frequency_hz, double amplitude_m = 0.002, double aperture_m = 0.005) {
  return R"({"name":"t","gravity_m_s2":9.81,"particles":{"density_kg_m3":2500},)"
         R"("deck":{"inclination_deg":0,"surface":{"type":"punched_plate","aperture_m":)" +
         std::to_string(aperture_m) + R"(,"bar_width_m":0.001}},)"
         R"("motion":{"type":"linear","frequency_hz":)" + std::to_string(frequency_hz) +
         R"(,"amplitude_m":)" + std::to_string(amplitude_m) + R"(,"stroke_angle_deg":45},)"
         R"("run":{"simulated_time_s":3,"seed":1}})";
}

inline NewJob make_job(int i, std::optional<int> priority = std::nullopt) {
  NewJob j;
  j.case_key = "key" + std::to_string(i);
  j.params_json = scene_json(20.0 + i);
  j.axes_json = R"({"/motion/frequency_hz":)" + std::to_string(20 + i) + "}";
  j.seed = i;
  j.priority = priority;
  return j;
}

inline std::vector<NewJob> make_jobs(int n, int first = 0) {
  std::vector<NewJob> v;
  for (int i = first; i < first + n; ++i) v.push_back(make_job(i));
  return v;
}

inline SweepSpec make_sweep(const std::string& name, int max_attempts = 3) {
  SweepSpec s;
  s.name = name;
  s.spec_json = R"({"name":")" + name + R"("})";
  s.spec_sha = "sha-" + name;
  s.max_attempts = max_attempts;
  s.fit_models_json = R"(["first_order","weibull"])";
  return s;
}

inline WorkerInfo worker(const std::string& id) {
  WorkerInfo w;
  w.worker_id = id;
  w.host = "testhost";
  w.pid = 42;
  return w;
}

// Two classes; class k loses mass linearly: m_k(t_i) = m0_k (1 - i / n_samples).
inline RunRecord make_run(int n_samples = 5, int n_passages = 3) {
  RunRecord r;
  r.solver_version = "0.1.0";
  r.git_hash = "abc123";
  r.wall_time_s = 1.5;
  r.n_steps = 1000;
  r.dt_s = 1e-5;
  r.classes = {{"fines", 0.003, 3.5e-5, 100, 3.5e-3}, {"coarse", 0.008, 6.7e-4, 10, 6.7e-3}};
  for (int i = 0; i < n_samples; ++i) {
    SampleRecord s;
    s.t_s = 0.01 * i;
    const double f = 1.0 - static_cast<double>(i) / n_samples;
    s.mass_kg = {3.5e-3 * f, 6.7e-3};
    s.count = {static_cast<int>(100 * f), 10};
    s.kinetic_energy_j = 1e-3 * i;
    r.samples.push_back(s);
  }
  for (int p = 0; p < n_passages; ++p) r.passages.push_back({p, 0, 0.005 * (p + 1), std::nullopt});
  return r;
}

inline std::int64_t scalar(Connection& c, const std::string& sql) {
  Statement s = c.prepare(sql);
  if (!s.step()) throw std::runtime_error("no row: " + sql);
  return s.column_int64(0);
}

inline std::string scalar_text(Connection& c, const std::string& sql) {
  Statement s = c.prepare(sql);
  if (!s.step()) throw std::runtime_error("no row: " + sql);
  return s.column_text(0);
}

}  // namespace sievebench::db::testing
