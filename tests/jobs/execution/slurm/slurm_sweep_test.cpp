// A small sweep through `sievebench work --backend slurm` on a REAL single-node Slurm on loopback
// (scripts/slurm-local-cluster.sh), with the real DEM solver: two cases that succeed, one that
// fails (an unsafe time step makes the solver report an instability), one task cancelled from
// outside (scancel), one job cancelled with `sievebench cancel` (which scancels its task), and one
// case that runs into its 1-minute Slurm time limit (--signal warning -> clean timeout recorded by
// run-task). The database must end with the right states, reasons and results; the successful and
// failing cases must give exactly what a local `work` gives (same scene + seed + build => the same
// residual samples bit for bit, the same fits, fitted by the service at ingest); a case with
// "resolution": "auto" must run its pilot on the node and come back with the same resolution
// record and fits as locally; `rerun` must work as for the local backend. A plain sbatch job
// that ignores its limit runs alongside and must end as TIMEOUT (Slurm's hard limit). This is the
// one slow test of the suite (the 1-minute minimum limit: about 65-95 s).
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

#include <nlohmann/json.hpp>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/result_store.h"
#include "db/sqlite.h"
#include "jobs/documents/example_scene.h"
#include "jobs/execution/slurm/failure_class.h"
#include "jobs/execution/slurm/slurm_commands.h"
#include "jobs/execution/slurm/squeue_parse.h"
#include "tests/jobs/execution/slurm/local_cluster.h"

namespace sievebench::jobs::slurm {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using testing::slurp;

// Simulated time of the cases that must still be running when they are cancelled: long enough to
// be caught RUNNING after their task's first case ended, short enough for the rerun to finish. The
// fines pass within the first second, then the remaining 50 coarse spheres cost about 0.05 s of
// wall time per simulated second on one core (measured): 150 s -> about 7 s.
constexpr double kLongCase_s = 150.0;

json base_scene() {
  json s = example_scene_json();
  s["run"]["simulated_time_s"] = 0.1;
  return s;
}

// Cases in job-id order: ok_a, ok_b, unstable, long_a (its task is scancel'ed), long_c (`cancel`),
// as one zip axis over the whole /run object (axis values must be distinct). dt_s = 5e-4 s is
// about four contact times (k = 1e4 N/m, 3 mm glass spheres: t_c ~ 1.3e-4 s), so the first impacts
// overlap beyond the solver's instability threshold (measured: "overlap 0.546 of radius > 0.25").
json main_sweep(int n_cases) {
  const json base = base_scene()["run"];
  std::vector<json> runs(5, base);
  runs[1]["simulated_time_s"] = 0.12;
  runs[2]["time_step"] = {{"dt_s", 5e-4}};
  runs[2]["allow_unsafe_time_step"] = true;
  runs[3]["simulated_time_s"] = kLongCase_s;
  runs[4]["simulated_time_s"] = kLongCase_s + 1.0;
  runs.resize(static_cast<std::size_t>(n_cases));
  return {{"name", "main"},
          {"base", base_scene()},
          {"mode", "zip"},
          {"axes", json::array({{{"path", "/run"}, {"values", runs}}})},
          {"max_attempts", 2}};
}

// One case that asks for the automatic resolution: a pilot over 2 seeds and the first 0.05 s of
// vibration (a few seconds of wall time), then the run at the chosen setting.
json auto_sweep() {
  json s = base_scene();
  s["run"]["resolution"] = {{"mode", "auto"}, {"tolerance_max_abs_delta_r", 0.05}, {"pilot_seeds", 2},
                            {"pilot_time_s", 0.05}};
  return {{"name", "auto"}, {"base", s}, {"max_attempts", 1}};
}

json slow_sweep() {
  json s = base_scene();
  s["run"]["simulated_time_s"] = 5000.0;  // about 4 minutes of wall time: only the time limit ends it
  return {{"name", "slow"}, {"base", s}, {"max_attempts", 1}};
}

struct JobView {
  std::string state, failure_class, last_error, external_id, attempt_message;
  int attempt = 0;
  std::optional<int> exit_code;
};

class SlurmSweep : public testing::LocalClusterTest {
 protected:
  void SetUp() override {
    LocalClusterTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    shared_ = dir_ / "shared";
    fs::create_directories(shared_);
    fs::create_directories(dir_ / "out");
  }

  ProcessResult sb(const std::vector<std::string>& args, double timeout_s = 120.0) const {
    std::vector<std::string> argv{SIEVEBENCH_EXE};
    argv.insert(argv.end(), args.begin(), args.end());
    ProcessOptions o = options_;
    o.timeout_s = timeout_s;
    return run_process(argv, o);
  }

  void submit(const std::string& db, const std::string& name, const json& sweep) const {
    const fs::path file = dir_ / (name + ".json");
    std::ofstream(file) << sweep.dump(1);
    const ProcessResult r = sb({"submit", file.string(), "--db", db});
    ASSERT_TRUE(r.ok()) << describe_failure({"sievebench submit"}, r) << "\n" << r.stdout_text << r.stderr_text;
  }

  std::vector<std::string> slurm_work(const std::string& db, const std::string& time_limit_s) const {
    return {"work", "--backend", "slurm", "--db", db, "--shared-dir", shared_.string(), "--time-limit",
            time_limit_s, "--poll-s", "0.5", "--cases-per-task", "2", "--array-max", "1",
            "--sbatch-arg=--oversubscribe"};
  }

  static JobView view(const std::string& db, std::int64_t job) {
    db::Connection c = db::Connection::open(db, db::OpenMode::read_only);
    const auto d = db::job_detail(c, db::JobId{job});
    JobView v;
    if (!d) return v;
    v.state = std::string(db::to_string(d->job.state));
    v.failure_class = d->job.failure_class.value_or("");
    v.last_error = d->job.last_error.value_or("");
    v.attempt = d->job.attempt;
    if (!d->attempts.empty()) {
      v.external_id = d->attempts.back().external_id.value_or("");
      v.attempt_message = d->attempts.back().message.value_or("");
      v.exit_code = d->attempts.back().exit_code;
    }
    return v;
  }

  static std::optional<db::RunId> run_of(const std::string& case_key, db::Connection& c) {
    db::Statement s = c.prepare("SELECT r.id FROM runs r JOIN jobs j ON j.id = r.job_id WHERE j.case_key = ?1");
    s.bind(1, case_key);
    if (!s.step()) return std::nullopt;
    return db::RunId{s.column_int64(0)};
  }

  // The run's resolution record without its measured CPU times (the pilot's choice, verdicts and
  // |dR| values are deterministic: same scenes, same seeds, same build).
  static json resolution_record(db::Connection& c, db::RunId run) {
    db::Statement s = c.prepare("SELECT json_extract(diagnostics_json, '$.resolution') FROM runs WHERE id = ?1");
    s.bind(1, run.value);
    if (!s.step() || s.is_null(0)) return nullptr;
    json r = json::parse(s.column_text(0));
    for (const char* k : {"reference_cpu_s", "chosen_cpu_s", "pilot_cpu_s"}) r.erase(k);
    for (json& t : r["tried"]) t.erase("median_cpu_s");
    return r;
  }

  // The fits of a run as written by the fitting stage, without their wall time: the residual
  // samples are identical bit for bit (asserted) and the fit is deterministic (fixed start seeds,
  // one thread), so every value must be identical, not merely close.
  static void expect_same_fits(db::Connection& a, db::RunId ra, db::Connection& b, db::RunId rb,
                               const std::string& what) {
    db::FitFilter fa, fb;
    fa.run_id = ra;
    fb.run_id = rb;
    const std::vector<db::FitRecord> x = db::list_fits(a, fa), y = db::list_fits(b, fb);
    ASSERT_FALSE(x.empty()) << what << ": no fits after the Slurm sweep";
    ASSERT_EQ(x.size(), y.size()) << what;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const std::string where = what + " " + x[i].model + " scope " + std::to_string(x[i].scope);
      EXPECT_EQ(x[i].model, y[i].model) << where;
      EXPECT_EQ(x[i].scope, y[i].scope) << where;
      EXPECT_EQ(x[i].status, y[i].status) << where;
      EXPECT_EQ(x[i].params_json, y[i].params_json) << where;
      EXPECT_EQ(x[i].std_errors_json, y[i].std_errors_json) << where;
      EXPECT_EQ(x[i].n_points, y[i].n_points) << where;
      EXPECT_EQ(x[i].sse, y[i].sse) << where;
      EXPECT_EQ(x[i].aicc, y[i].aicc) << where;
    }
  }

  static std::string case_key(const std::string& db, std::int64_t job) {
    db::Connection c = db::Connection::open(db, db::OpenMode::read_only);
    return db::job_detail(c, db::JobId{job})->job.case_key;
  }

  std::optional<TaskRecord> active_task(const std::string& label) const {
    const auto us = label.find('_');
    if (us == std::string::npos) return std::nullopt;
    const ProcessResult r = slurm(squeue_argv({std::stoll(label.substr(0, us))}));
    if (!r.ok()) return std::nullopt;
    return find_task(parse_squeue(r.stdout_text), std::stoll(label.substr(0, us)), std::stoi(label.substr(us + 1)));
  }

  fs::path shared_;
};

TEST_F(SlurmSweep, SweepWithFailureCancelsTimeLimitAndRerun) {
  const auto t0 = Clock::now();
  const std::string db = (dir_ / "slurm.db").string();
  ASSERT_TRUE(sb({"init", "--db", db}).ok());

  // Slurm's hard limit: a plain job that ignores it (no --signal) must end as TIMEOUT.
  std::ofstream(dir_ / "overrun.sh") << "#!/bin/sh\nsleep 300\n";
  fs::permissions(dir_ / "overrun.sh", fs::perms::owner_all, fs::perm_options::add);
  SbatchRequest overrun;
  overrun.script_path = (dir_ / "overrun.sh").string();
  overrun.job_name = "sb-test-overrun";
  overrun.time_limit_s = 60;
  overrun.output_path = (dir_ / "out" / "%A_%a.out").string();
  overrun.extra_args = {"--oversubscribe"};
  const ProcessResult o = slurm(build_sbatch_argv(overrun));
  ASSERT_TRUE(o.ok()) << describe_failure({"sbatch"}, o);
  const std::int64_t overrun_id = parse_sbatch_parsable(o.stdout_text).job_id;

  // Driver 1: only the slow case (job 1), with the 1-minute minimum limit; runs in the background.
  ASSERT_NO_FATAL_FAILURE(submit(db, "slow", slow_sweep()));
  std::vector<std::string> slow_args = slurm_work(db, "60");
  slow_args.insert(slow_args.end(), {"--max-jobs", "1"});
  auto slow_driver = std::async(std::launch::async, [this, slow_args] { return sb(slow_args, 200.0); });
  const auto until = Clock::now() + std::chrono::seconds(30);
  while (view(db, 1).external_id.empty() && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_FALSE(view(db, 1).external_id.empty()) << "the slow case was not submitted";

  // Driver 2: the main sweep (jobs 2..6) in tasks {2,3} {4,5} {6}, one array each (--array-max 1).
  ASSERT_NO_FATAL_FAILURE(submit(db, "main", main_sweep(5)));
  auto main_driver = std::async(std::launch::async, [this, db] { return sb(slurm_work(db, "600"), 150.0); });

  bool scancelled = false, cancelled = false, status_seen = false;
  std::string long_c_label;
  while (main_driver.wait_for(std::chrono::milliseconds(200)) != std::future_status::ready) {
    ASSERT_LT(Clock::now() - t0, std::chrono::seconds(140)) << "main sweep did not finish";
    const JobView unstable = view(db, 4), long_a = view(db, 5), long_c = view(db, 6);
    // From outside: scancel the task of job 5 once its first case (job 4) is recorded.
    if (!scancelled && unstable.state == "failed" && !long_a.external_id.empty()) {
      const auto t = active_task(long_a.external_id);
      if (t && t->state == SlurmState::running) {
        ASSERT_TRUE(slurm(scancel_argv({long_a.external_id})).ok());
        scancelled = true;
      }
    }
    if (!cancelled && !long_c.external_id.empty()) {
      const auto t = active_task(long_c.external_id);
      if (t && t->state == SlurmState::running) {
        if (!status_seen) {
          const ProcessResult st = sb({"status", "--db", db});
          ASSERT_TRUE(st.ok()) << st.stderr_text;
          EXPECT_NE(st.stdout_text.find("slurm_job"), std::string::npos) << st.stdout_text;
          EXPECT_NE(st.stdout_text.find(long_c.external_id), std::string::npos) << st.stdout_text;
          EXPECT_NE(st.stdout_text.find("RUNNING"), std::string::npos) << st.stdout_text;
          status_seen = true;
        }
        const ProcessResult r = sb({"cancel", "--db", db, "6"});
        ASSERT_TRUE(r.ok()) << r.stderr_text;
        EXPECT_NE(r.stdout_text.find("scancel " + long_c.external_id), std::string::npos) << r.stdout_text;
        long_c_label = long_c.external_id;
        cancelled = true;
      }
    }
  }
  const ProcessResult main_out = main_driver.get();
  std::cout << "[sweep] main driver done after " << std::chrono::duration<double>(Clock::now() - t0).count()
            << " s:\n" << main_out.stdout_text << main_out.stderr_text;
  ASSERT_TRUE(main_out.ok()) << describe_failure({"work --backend slurm"}, main_out);
  ASSERT_TRUE(scancelled && cancelled && status_seen) << "the long cases finished before they could be cancelled";
  // Three sbatch calls (one per task, --array-max 1).
  int arrays = 0;
  for (auto p = main_out.stdout_text.find(" = tasks "); p != std::string::npos;
       p = main_out.stdout_text.find(" = tasks ", p + 1)) {
    ++arrays;
  }
  EXPECT_EQ(arrays, 3) << main_out.stdout_text;

  EXPECT_EQ(view(db, 2).state, "done");
  EXPECT_EQ(view(db, 3).state, "done");
  const JobView unstable = view(db, 4);
  EXPECT_EQ(unstable.state, "failed");
  EXPECT_EQ(unstable.failure_class, "unstable");
  const JobView long_a = view(db, 5);
  EXPECT_EQ(long_a.state, "failed");
  EXPECT_EQ(long_a.failure_class, "cancelled");
  EXPECT_NE(long_a.attempt_message.find("CANCELLED"), std::string::npos) << long_a.attempt_message;
  const JobView long_c = view(db, 6);
  EXPECT_EQ(long_c.state, "cancelled");
  // `cancel` scancel'ed the task: Slurm ended it as CANCELLED.
  {
    const auto us = long_c_label.find('_');
    const auto rec = find_task(completed(), std::stoll(long_c_label.substr(0, us)), std::stoi(long_c_label.substr(us + 1)));
    ASSERT_TRUE(rec) << slurp(dir_ / "log" / "jobcomp.log");
    EXPECT_EQ(rec->state, SlurmState::cancelled);
  }

  // The same three short cases through the local backend: identical results and reasons.
  const std::string local_db = (dir_ / "local.db").string();
  ASSERT_TRUE(sb({"init", "--db", local_db}).ok());
  ASSERT_NO_FATAL_FAILURE(submit(local_db, "main", main_sweep(3)));
  ASSERT_NO_FATAL_FAILURE(submit(local_db, "auto", auto_sweep()));
  const ProcessResult local = sb({"work", "--db", local_db, "-j", "1", "--quiet"});
  ASSERT_TRUE(local.ok()) << describe_failure({"work"}, local) << local.stderr_text;
  {
    db::Connection cs = db::Connection::open(db, db::OpenMode::read_only);
    db::Connection cl = db::Connection::open(local_db, db::OpenMode::read_only);
    for (int job : {2, 3}) {
      const std::string key = case_key(db, job);
      const auto rs = run_of(key, cs), rl = run_of(key, cl);
      ASSERT_TRUE(rs && rl) << "case " << key;
      const auto a = db::load_residual_curves(cs, *rs), b = db::load_residual_curves(cl, *rl);
      ASSERT_EQ(a.size(), b.size());
      ASSERT_FALSE(a.empty());
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_FALSE(a[k].t_s.empty());
        EXPECT_EQ(a[k].t_s, b[k].t_s) << "class " << k;
        EXPECT_EQ(a[k].mass_kg, b[k].mass_kg) << "class " << k;
        EXPECT_EQ(a[k].count, b[k].count) << "class " << k;
      }
      expect_same_fits(cs, *rs, cl, *rl, "job " + std::to_string(job));
    }
    const JobView local_unstable = view(local_db, 3);
    EXPECT_EQ(local_unstable.state, "failed");
    EXPECT_EQ(local_unstable.failure_class, unstable.failure_class);
    EXPECT_EQ(local_unstable.last_error, unstable.last_error);
  }

  // rerun works as for the local backend: the cancelled case now completes, the unstable one fails
  // the same way at its second attempt.
  ASSERT_TRUE(sb({"rerun", "--db", db, "--reason", "cancelled"}).ok());
  ASSERT_TRUE(sb({"rerun", "--db", db, "--reason", "unstable"}).ok());
  ASSERT_NO_FATAL_FAILURE(submit(db, "auto", auto_sweep()));  // job 7, worked by the same driver
  const ProcessResult again = sb(slurm_work(db, "600"), 120.0);
  std::cout << "[sweep] rerun:\n" << again.stdout_text << again.stderr_text;
  ASSERT_TRUE(again.ok()) << describe_failure({"work --backend slurm"}, again);
  const JobView long_a2 = view(db, 5), unstable2 = view(db, 4);
  EXPECT_EQ(long_a2.state, "done");
  EXPECT_EQ(long_a2.attempt, 2);
  EXPECT_EQ(unstable2.state, "failed");
  EXPECT_EQ(unstable2.attempt, 2);
  EXPECT_EQ(unstable2.last_error, unstable.last_error);

  // "resolution": "auto" on Slurm: the pilot ran in the task, and the service stored the same
  // resolution record and the same fits as the local worker.
  {
    const JobView automatic = view(db, 7);
    ASSERT_EQ(automatic.state, "done") << automatic.last_error;
    db::Connection cs = db::Connection::open(db, db::OpenMode::read_only);
    db::Connection cl = db::Connection::open(local_db, db::OpenMode::read_only);
    const std::string key = case_key(db, 7);
    const auto rs = run_of(key, cs), rl = run_of(key, cl);
    ASSERT_TRUE(rs && rl) << "case " << key;
    const json slurm_res = resolution_record(cs, *rs), local_res = resolution_record(cl, *rl);
    ASSERT_TRUE(slurm_res.is_object()) << "no resolution record after the Slurm sweep";
    EXPECT_EQ(slurm_res["source"], "pilot");
    EXPECT_GT(slurm_res["pilot_runs"].get<int>(), 0);  // its own pilot, on the compute node
    EXPECT_EQ(slurm_res, local_res);
    const auto a = db::load_residual_curves(cs, *rs), b = db::load_residual_curves(cl, *rl);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].mass_kg, b[k].mass_kg) << "class " << k;
    expect_same_fits(cs, *rs, cl, *rl, "auto job");
  }

  // The slow case: the warning ahead of its 1-minute limit made run-task record a clean timeout.
  const ProcessResult slow_out = slow_driver.get();
  std::cout << "[sweep] slow driver done after " << std::chrono::duration<double>(Clock::now() - t0).count()
            << " s:\n" << slow_out.stdout_text << slow_out.stderr_text;
  ASSERT_TRUE(slow_out.ok()) << describe_failure({"work --backend slurm"}, slow_out);
  const JobView slow = view(db, 1);
  EXPECT_EQ(slow.state, "failed");
  EXPECT_EQ(slow.failure_class, "timeout");
  EXPECT_NE(slow.last_error.find("time-limit warning"), std::string::npos) << slow.last_error;
  {
    const auto us = slow.external_id.find('_');
    const auto rec = find_task(completed(), std::stoll(slow.external_id.substr(0, us)),
                               std::stoi(slow.external_id.substr(us + 1)));
    ASSERT_TRUE(rec);
    EXPECT_EQ(rec->exit_code, kCleanTimeoutExitCode);
  }

  // Slurm's own limit on the plain job.
  const auto end = Clock::now() + std::chrono::seconds(150);
  std::optional<TaskRecord> over;
  while (Clock::now() < end) {
    for (const auto& r : completed()) {
      if (r.array_job_id == overrun_id) over = r;
    }
    if (over) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  std::cout << "[sweep] overrun ended after " << elapsed << " s\n";
  ASSERT_TRUE(over) << slurp(dir_ / "log" / "jobcomp.log");
  EXPECT_EQ(over->state, SlurmState::timeout);
  EXPECT_EQ(classify(*over).failure, db::FailureClass::timeout);
  EXPECT_GE(elapsed, 59.0);  // never before the 60 s limit
}

}  // namespace
}  // namespace sievebench::jobs::slurm
