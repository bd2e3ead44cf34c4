// The sweep service end to end with real processes of the real binary. Jobs run through the test
// double solver (jobs/execution/fake_run.h, selected by SIEVEBENCH_TEST_FAKE_SOLVER) unless stated: these
// tests check queue semantics (exactly-once completion, leases, signals, failure classes), which
// must not depend on the DEM solver's speed; the double's directives in the scene name make a run
// slow, unstable or crash on demand. RealSolverTinyScenes and RealSolverUnstableAndOvertime... run
// the real solver.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sqlite3.h>

#include <chrono>
#include <fstream>
#include <random>
#include <regex>
#include <set>

#include "db/migrations.h"
#include "jobs/execution/worker.h"
#include "tests/integration/process_harness.h"

namespace sievebench::testing {
namespace {

// Lease of the tests: short so that expiry is observed within a second (heartbeat every lease/3).
constexpr double kLease_s = 1.0;

nlohmann::json sweep(const std::string& name, const nlohmann::json& names, int replicates = 1, int max_attempts = 3) {
  nlohmann::json s = {{"name", name},
                      {"base", short_scene("base")},
                      {"axes", {{{"path", "/name"}, {"values", names}}}},
                      {"replicates", replicates},
                      {"max_attempts", max_attempts}};
  return s;
}

void expect_integrity(const Sandbox& box) {
  db::Connection c = box.connect();
  db::Statement s = c.prepare("PRAGMA integrity_check");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.column_text(0), "ok");
}

// Every done run has a fit row for each model of its sweep (the sweeps of these tests name none:
// every model, at least one row) and none is left pending.
void expect_every_done_run_fitted(const Sandbox& box) {
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs r JOIN jobs j ON j.id = r.job_id WHERE j.state = 'done'"
                       " AND NOT EXISTS (SELECT 1 FROM fits f WHERE f.run_id = r.id)"),
            0);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs WHERE fits_pending = 1"), 0);
  EXPECT_EQ(box.scalar("SELECT count(DISTINCT n) FROM (SELECT count(DISTINCT model) AS n FROM fits GROUP BY run_id)"),
            box.scalar("SELECT count(*) > 0 FROM fits"));  // the same number of models for every run
}

TEST(Service, ManyWorkersOneDatabaseEveryJobDoneExactlyOnce) {
  Sandbox box;
  box.write("sweep.json", sweep("many", {"a", "b"}, 500).dump());  // 2 points x 500 seeds
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const auto r = box.run({"work", "-j", "4", "--lease-s", "5", "--quiet"}, kFakeEnv, 170.0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs"), 1000);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 1000);
  // No double claim: one attempt per job, one run per job, every attempt done.
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts"), 1000);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'done' AND n = 1"), 1000);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs"), 1000);
  EXPECT_EQ(box.scalar("SELECT count(DISTINCT job_id) FROM runs"), 1000);
  // Work was really shared by several worker processes.
  EXPECT_GE(box.scalar("SELECT count(DISTINCT worker_id) FROM attempts"), 2);
  expect_integrity(box);
}

TEST(Service, KilledWorkerLosesNothingLeaseExpiresAndJobIsReclaimed) {
  Sandbox box;
  box.write("sweep.json", sweep("kill", {"slow fake:sleep=1.5"}).dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const pid_t a = box.start({"worker", "--lease-s", "1"}, kFakeEnv, "a");
  ASSERT_TRUE(Sandbox::wait_until([&] { return box.scalar("SELECT count(*) FROM jobs WHERE state='running'") == 1; }, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // mid-job
  ::kill(a, SIGKILL);
  EXPECT_EQ(box.wait(a, 5, "a").signal, SIGKILL);
  const pid_t b = box.start({"worker", "--lease-s", "1"}, kFakeEnv, "b");
  const auto rb = box.wait(b, 20, "b");
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_EQ(box.text("SELECT state FROM jobs WHERE id = 1"), "done");
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs WHERE job_id = 1"), 1);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE job_id = 1"), 2);
  EXPECT_EQ(box.text("SELECT outcome || '/' || failure_class FROM attempts WHERE job_id = 1 AND n = 1"),
            "failed/lease_expired");
  EXPECT_EQ(box.scalar("SELECT pid FROM attempts WHERE job_id = 1 AND n = 1"), a);
  EXPECT_EQ(box.text("SELECT outcome FROM attempts WHERE job_id = 1 AND n = 2"), "done");
  EXPECT_EQ(box.scalar("SELECT pid FROM attempts WHERE job_id = 1 AND n = 2"), b);
  expect_every_done_run_fitted(box);
  expect_integrity(box);
}

// SIGKILL while the worker fits the run it has just stored (the run is done, its fits not yet
// written): the run stays `fits pending`, `status` counts it, and the next `work` fits it. The kill
// lands in the fitting stage by watching for a run whose fitting is leased but not finished; the
// fitting of 2 s of samples with every model takes tens of milliseconds, the poll is 1 ms, and the
// loop restarts the worker until one kill landed there (at most 20 tries).
TEST(Service, WorkerKilledWhileFittingLeavesTheRunPendingAndTheNextWorkFitsIt) {
  Sandbox box;
  nlohmann::json s = sweep("fitkill", {"a", "b", "c", "d"}, 10);
  s["base"]["run"]["simulated_time_s"] = 2.0;
  box.write("sweep.json", s.dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  int killed_while_fitting = 0;
  for (int attempt = 0; attempt < 20 && killed_while_fitting == 0; ++attempt) {
    const pid_t w = box.start({"worker", "--lease-s", "3"}, kFakeEnv, "w");  // its fit lease ends 3 s after
    db::Connection ro = box.connect();
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    bool fitting = false;
    while (!fitting && std::chrono::steady_clock::now() < end) {
      db::Statement q = ro.prepare(
          "SELECT count(*) FROM runs r WHERE r.fits_pending = 1 AND r.fit_leased_by = ?1"
          " AND NOT EXISTS (SELECT 1 FROM fits f WHERE f.run_id = r.id)");
      q.bind(1, jobs::local_worker_id(w));
      fitting = q.step() && q.column_int64(0) > 0;
      if (!fitting) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ::kill(w, SIGKILL);
    box.wait(w, 5, "w");
    if (fitting && box.scalar("SELECT count(*) FROM runs WHERE fits_pending = 1") > 0) ++killed_while_fitting;
  }
  ASSERT_GE(killed_while_fitting, 1) << "no kill landed in the fitting stage";
  const std::int64_t pending = box.scalar("SELECT count(*) FROM runs WHERE fits_pending = 1");
  // Every done run has its fits or is reported pending.
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs r WHERE r.fits_pending = 0"
                       " AND NOT EXISTS (SELECT 1 FROM fits f WHERE f.run_id = r.id)"),
            0);
  const auto st = box.run({"status"});
  ASSERT_EQ(st.exit_code, 0) << st.err;
  EXPECT_NE(st.out.find(std::to_string(pending) + " done run(s) still to be fitted"), std::string::npos) << st.out;
  const auto csv = box.run({"status", "--format", "csv"});
  EXPECT_NE(csv.out.find(",fits_pending"), std::string::npos) << csv.out;

  const auto r = box.run({"work", "-j", "2", "--lease-s", "30", "--quiet"}, kFakeEnv, 170);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 40);
  expect_every_done_run_fitted(box);
  const auto after = box.run({"status"});
  EXPECT_EQ(after.out.find("still to be fitted"), std::string::npos) << after.out;
  expect_integrity(box);
}

TEST(Service, SupervisorRecordsACrashedWorkersJobWithItsSignal) {
  Sandbox box;
  box.write("sweep.json", sweep("crash", {"ok", "dies fake:abort"}, 1, 2).dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const auto r = box.run({"work", "-j", "1", "--lease-s", "5", "--quiet"}, kFakeEnv, 60);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("killed by signal 6"), std::string::npos) << r.err;
  EXPECT_EQ(box.text("SELECT state FROM jobs WHERE id = 1"), "done");
  EXPECT_EQ(box.text("SELECT state || '/' || failure_class FROM jobs WHERE id = 2"), "failed/crash");
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE job_id = 2 AND failure_class = 'crash' AND signal = 6"), 2);
  // Attributed by the supervisor at once, not by lease expiry.
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE failure_class = 'lease_expired'"), 0);
  expect_integrity(box);
}

TEST(Service, SigtermMidSweepReleasesJobsAndWritesNothingHalfway) {
  Sandbox box;
  box.write("sweep.json", sweep("term", {"slow fake:sleep=3"}, 6).dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const pid_t w = box.start({"work", "-j", "2", "--lease-s", "30", "--quiet"}, kFakeEnv, "w");
  ASSERT_TRUE(Sandbox::wait_until([&] { return box.scalar("SELECT count(*) FROM jobs WHERE state='running'") == 2; }, 10));
  ::kill(w, SIGTERM);
  const auto r = box.wait(w, 10, "w");
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 1) << r.err;  // interrupted
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'running'"), 0);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'running'"), 0);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'released'"), 2);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs"), 0);  // nothing half-written
  expect_integrity(box);
}

TEST(Service, FailureClassesRerunResubmitAndReadOnlySql) {
  Sandbox box;
  nlohmann::json s = sweep("classes", {"ok", "boom fake:unstable", "slow fake:sleep=5"});
  s["time_limit_s"] = 0.5;
  box.write("sweep.json", s.dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  auto r = box.run({"work", "-j", "2", "--lease-s", "2", "--quiet"}, kFakeEnv, 60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(box.text("SELECT state FROM jobs WHERE json_extract(axes_json, '$./name') = 'ok'"), "done");
  EXPECT_EQ(box.text("SELECT state || '/' || failure_class FROM jobs WHERE id = 2"), "failed/unstable");
  EXPECT_NE(box.text("SELECT last_error FROM jobs WHERE id = 2").find("fake instability (test double) at t_s="),
            std::string::npos);
  EXPECT_EQ(box.text("SELECT state || '/' || failure_class FROM jobs WHERE id = 3"), "failed/timeout");
  const auto st = box.run({"status", "classes"});
  EXPECT_EQ(st.exit_code, 0);
  EXPECT_NE(st.out.find("unstable"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("timeout"), std::string::npos) << st.out;

  // Resubmitting the same sweep adds nothing.
  r = box.run({"submit", "sweep.json"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("0 new, 3 already present"), std::string::npos) << r.out;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs"), 3);

  // rerun --failed: new attempts, history kept.
  r = box.run({"rerun", "--failed"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("2 jobs re-queued"), std::string::npos) << r.out;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'queued'"), 2);
  r = box.run({"work", "-j", "2", "--lease-s", "2", "--quiet"}, kFakeEnv, 60);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE job_id IN (2, 3)"), 4);
  EXPECT_EQ(box.scalar("SELECT max(n) FROM attempts WHERE job_id = 3"), 2);
  const auto show = box.run({"show", "3", "--format", "json"});
  ASSERT_EQ(show.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(show.out)["attempts"].size(), 2u);

  // --sql runs on a read-only connection: every kind of write is refused and changes nothing.
  for (const std::string sql : {"DELETE FROM jobs", "UPDATE jobs SET state = 'queued'", "DROP TABLE runs",
                                "INSERT INTO sweeps (name, spec_json, spec_sha, created_at) VALUES ('x','{}','',0)",
                                "PRAGMA user_version = 7", "ATTACH DATABASE 'x.db' AS x", "VACUUM",
                                "SELECT 1; DELETE FROM jobs"}) {
    const auto q = box.run({"query", "--sql", sql});
    EXPECT_NE(q.exit_code, 0) << sql;
  }
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs"), 3);
  EXPECT_EQ(box.scalar("PRAGMA user_version"), db::latest_schema_version());
  EXPECT_FALSE(std::filesystem::exists(box.path("x.db")));
  const auto q = box.run({"query", "--sql", "SELECT count(*) AS n FROM v_runs", "--format", "json"});
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_EQ(nlohmann::json::parse(q.out)[0]["n"], 1);
  expect_integrity(box);
}

TEST(Service, RealSolverTinyScenes) {
  Sandbox box;
  nlohmann::json base = jobs::example_scene_json();
  base["particles"]["classes"] = {{{"name", "fines"}, {"diameter_m", 0.003}, {"count", 3}},
                                  {{"name", "over"}, {"diameter_m", 0.007}, {"count", 1}}};
  base["run"]["settle_time_s"] = 0.005;
  base["run"]["simulated_time_s"] = 0.02;
  nlohmann::json s = {{"name", "tiny"},
                      {"base", base},
                      {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {20, 30}}}}},
                      {"replicates", 2}};
  box.write("sweep.json", s.dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const auto r = box.run({"work", "-j", "2", "--quiet"}, {}, 120);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 4);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs WHERE solver_version NOT LIKE '%+fake'"), 4);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM size_classes"), 8);
  const auto e = box.run({"export", "--sweep", "tiny", "--out", "res.csv"});
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(box.read("res.csv").rfind("run_id,job_id,sweep,case_key,seed,size_class", 0), 0u);
  expect_integrity(box);
}

// The failure classes with the real DEM solver (no SIEVEBENCH_TEST_FAKE_SOLVER):
//  * unstable: 30 fines of the example scene (3 mm, k_n = 1e4 N/m, contact time
//    t_c = pi sqrt(m_eff / k_n) ~ 1.3e-4 s) stepped with a fixed dt = 2 ms ~ 15 t_c (accepted
//    only with allow_unsafe_time_step). A sphere landing at ~0.5 m/s moves 1 mm = 0.67 radius per
//    step into the blanking plate; the contact force k_n * overlap over a whole step throws it out
//    at tens of m/s, past the solver's speed bound v_max (~13 m/s here, solver/engine.h), so the
//    run stops as unstable during the 0.1 s of settling, within a few dozen steps.
//  * timeout: the unchanged example scene (170 particles, dt = t_c / 20) with 5 s simulated, i.e.
//    ~10^6 steps, far beyond a 0.4 s wall-time limit; the worker checks the limit at every
//    progress call (200 steps, milliseconds apart).
// Neither is retried (deterministic); rerun --failed gives each a second attempt, which fails the
// same way, and the first attempt stays in the history.
TEST(Service, RealSolverUnstableAndOvertimeJobsFailWithTheirReasonAndRerun) {
  Sandbox box;
  nlohmann::json unstable = jobs::example_scene_json();
  unstable["name"] = "unstable";
  unstable["particles"]["classes"] = {{{"name", "fines"}, {"diameter_m", 0.003}, {"count", 30}}};
  unstable["run"]["settle_time_s"] = 0.1;
  unstable["run"]["simulated_time_s"] = 0.05;
  unstable["run"]["time_step"] = {{"dt_s", 0.002}};
  unstable["run"]["allow_unsafe_time_step"] = true;
  box.write("unstable.json", nlohmann::json{{"name", "unstable"}, {"base", unstable}}.dump());
  nlohmann::json slow = jobs::example_scene_json();
  slow["name"] = "overtime";
  slow["run"]["simulated_time_s"] = 5.0;
  box.write("overtime.json", nlohmann::json{{"name", "overtime"}, {"base", slow}, {"time_limit_s", 0.4}}.dump());
  ASSERT_EQ(box.run({"submit", "unstable.json"}).exit_code, 0);
  ASSERT_EQ(box.run({"submit", "overtime.json"}).exit_code, 0);
  const std::string unstable_job = "(SELECT j.id FROM jobs j JOIN sweeps s ON s.id = j.sweep_id WHERE s.name = 'unstable')";
  const std::string overtime_job = "(SELECT j.id FROM jobs j JOIN sweeps s ON s.id = j.sweep_id WHERE s.name = 'overtime')";

  for (int round = 1; round <= 2; ++round) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = box.run({"work", "-j", "2", "--quiet"}, {}, 60);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_LT(wall_s, 15.0) << "the limit must stop the overtime run";
    EXPECT_EQ(box.text("SELECT state || '/' || failure_class FROM jobs WHERE id = " + unstable_job), "failed/unstable");
    EXPECT_EQ(box.text("SELECT state || '/' || failure_class FROM jobs WHERE id = " + overtime_job), "failed/timeout");
    EXPECT_EQ(box.scalar("SELECT attempt FROM jobs WHERE id = " + unstable_job), round);
    EXPECT_EQ(box.scalar("SELECT attempt FROM jobs WHERE id = " + overtime_job), round);
    // Every attempt so far failed with the job's reason: history kept across the rerun.
    EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'failed' AND failure_class = 'unstable'"
                         " AND job_id = " + unstable_job),
              round);
    EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'failed' AND failure_class = 'timeout'"
                         " AND job_id = " + overtime_job),
              round);
    if (round == 1) {
      const auto rr = box.run({"rerun", "--failed"});
      ASSERT_EQ(rr.exit_code, 0) << rr.err;
      EXPECT_NE(rr.out.find("2 jobs re-queued"), std::string::npos) << rr.out;
      EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'queued'"), 2);
    }
  }
  // The solver's own instability record (cause, time, particle), not the test double's text.
  const std::string why = box.text("SELECT last_error FROM jobs WHERE id = " + unstable_job);
  EXPECT_NE(why.find(" at t_s="), std::string::npos) << why;
  EXPECT_NE(why.find(", particle "), std::string::npos) << why;
  EXPECT_EQ(why.find("test double"), std::string::npos) << why;
  EXPECT_NE(box.text("SELECT last_error FROM jobs WHERE id = " + overtime_job).find("wall-time limit 0.4 s exceeded"),
            std::string::npos);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM runs"), 0);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'running'"), 0);
  expect_integrity(box);
}

TEST(Service, DemoIsIdempotent) {
  Sandbox box;
  const auto first = box.run({"demo", "-j", "2"}, kFakeEnv, 120);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::int64_t jobs = box.scalar("SELECT count(*) FROM jobs");
  EXPECT_GT(jobs, 0);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), jobs);
  const auto t0 = std::chrono::steady_clock::now();
  const auto second = box.run({"demo", "-j", "2"}, kFakeEnv, 60);
  const double second_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.out.find("0 new, " + std::to_string(jobs) + " already present"), std::string::npos) << second.out;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs"), jobs);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts"), jobs);  // nothing ran again
  EXPECT_LT(second_s, 10.0);
  expect_integrity(box);
}


std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A database written by some other program: the plain sqlite3 API, no sievebench code involved.
void write_foreign_db(const std::string& path, const std::string& sql) {
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  const int rc = sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  ASSERT_EQ(rc, SQLITE_OK);
}

// Every command that writes (init, submit, work, cancel, rerun) refuses a database that is not
// ours and leaves it byte-identical, without a -wal/-shm/-journal file: one without our tables and
// one with a `jobs` table and a user_version (before: 11 tables added / WAL switched on).
TEST(Service, ForeignDatabasesAreRefusedByEveryWritingCommandAndStayByteIdentical) {
  Sandbox box;
  box.write("sweep.json", sweep("foreign", {"a"}).dump());
  const std::vector<std::pair<std::string, std::string>> foreign{
      {"notes.db", "CREATE TABLE notes (body TEXT); INSERT INTO notes VALUES ('private');"},
      {"other.db", "PRAGMA user_version = 3; CREATE TABLE jobs (id INTEGER PRIMARY KEY, what TEXT);"
                   "INSERT INTO jobs (what) VALUES ('theirs');"}};
  for (const auto& [name, sql] : foreign) {
    const std::string path = box.path(name);
    {
      const auto mk = box.run({"query", "--db", path, "--sql", "SELECT 1"});  // absent file: refused
      EXPECT_NE(mk.exit_code, 0);
      EXPECT_FALSE(std::filesystem::exists(path));
    }
    write_foreign_db(path, sql);
    const std::string before = file_bytes(path);
    const std::vector<std::vector<std::string>> commands{{"init", "--db", path},
                                                          {"submit", "sweep.json", "--db", path},
                                                          {"work", "--db", path, "-j", "1", "--quiet"},
                                                          {"cancel", "--db", path, "1"},
                                                          {"rerun", "--db", path, "--failed"},
                                                          {"status", "--db", path}};
    for (const auto& cmd : commands) {
      const auto r = box.run(cmd, kFakeEnv);
      EXPECT_EQ(r.exit_code, 1) << cmd[0] << ": " << r.out << r.err;
      EXPECT_NE(r.err.find(path + " is not a sievebench database"), std::string::npos) << cmd[0] << ": " << r.err;
      EXPECT_EQ(r.err.find("private"), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find("theirs"), std::string::npos) << r.err;
      EXPECT_EQ(file_bytes(path), before) << cmd[0] << " changed " << name;
      for (const char* suffix : {"-wal", "-shm", "-journal"}) {
        EXPECT_FALSE(std::filesystem::exists(path + suffix)) << cmd[0] << " left " << name << suffix;
      }
    }
  }
}

// 4 KB of random bytes, or a zeroed page, in the middle of a database with jobs: submit and work
// refuse with a message that says how to recover, nothing more is written (the file stays
// byte-identical), and `check` reports the damage (exit 1). An intact database checks ok.
TEST(Service, DamagedDatabaseRefusesWritesAndCheckReportsIt) {
  for (const bool zeroed : {false, true}) {
    Sandbox box;
    box.write("sweep.json", sweep("big", {"a", "b"}, 100).dump());
    box.write("more.json", sweep("more", {"c"}, 100).dump());
    ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
    const auto ok = box.run({"check"});
    EXPECT_EQ(ok.exit_code, 0) << ok.out << ok.err;
    EXPECT_NE(ok.out.find(" ok "), std::string::npos) << ok.out;
    // Checkpointed into the file when the last writer closed (a reader may leave an empty -wal).
    ASSERT_TRUE(!std::filesystem::exists(box.db() + "-wal") || std::filesystem::file_size(box.db() + "-wal") == 0);
    const std::int64_t page = box.scalar("PRAGMA page_size");
    const std::int64_t pages = box.scalar("PRAGMA page_count");
    ASSERT_GE(pages, 16);
    {
      std::string damage(4096, '\0');
      std::mt19937 rng(7);
      if (!zeroed) {
        for (char& ch : damage) ch = static_cast<char>(rng() & 0xff);
      }
      std::fstream f(box.db(), std::ios::binary | std::ios::in | std::ios::out);
      f.seekp((pages / 2) * page);
      f.write(damage.data(), static_cast<std::streamsize>(std::min<std::int64_t>(page, 4096)));
    }
    const std::string before = file_bytes(box.db());
    for (const std::vector<std::string>& cmd : std::vector<std::vector<std::string>>{
             {"submit", "more.json"}, {"work", "-j", "1", "--quiet"}, {"init"}, {"rerun", "--failed"}}) {
      const auto r = box.run(cmd, kFakeEnv);
      EXPECT_EQ(r.exit_code, 1) << cmd[0] << ": " << r.out << r.err;
      EXPECT_NE(r.err.find("is damaged"), std::string::npos) << cmd[0] << ": " << r.err;
      EXPECT_NE(r.err.find("sqlite3 ./sievebench.db .dump"), std::string::npos) << r.err;  // the --db given
      EXPECT_NE(r.err.find("Restore a backup"), std::string::npos) << r.err;
      EXPECT_EQ(file_bytes(box.db()), before) << cmd[0] << " wrote into the damaged file";
    }
    const auto c = box.run({"check"});
    EXPECT_EQ(c.exit_code, 1) << c.out << c.err;
    EXPECT_NE(c.out.find("is damaged"), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("integrity_check: "), std::string::npos) << c.out;
    EXPECT_EQ(file_bytes(box.db()), before);
  }
}

// Read commands on a database the user may read but not write: the test (root) runs them as
// `nobody` with setpriv, on a root-owned 0644 file in a root-owned 0755 directory, so neither the
// file nor a -wal/-shm next to it can be written (a write as nobody is shown to fail first).
// Before: "attempt to write a readonly database [PRAGMA user_version]".
TEST(Service, ReadCommandsWorkWithReadButNotWriteAccess) {
  if (::getuid() != 0 || ::access("/usr/bin/setpriv", X_OK) != 0) GTEST_SKIP() << "needs root and setpriv";
  Sandbox box;
  box.write("sweep.json", sweep("ro", {"a", "b"}).dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  ASSERT_EQ(box.run({"work", "-j", "1", "--quiet"}, kFakeEnv, 60).exit_code, 0);
  ASSERT_FALSE(std::filesystem::exists(box.db() + "-shm"));
  std::filesystem::permissions(box.dir(), std::filesystem::perms(0755));
  std::filesystem::permissions(box.db(), std::filesystem::perms(0644));
  const std::string before = file_bytes(box.db());
  auto as_nobody = [&](std::vector<std::string> args) {
    std::vector<std::string> full{"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", SIEVEBENCH_EXE};
    full.insert(full.end(), args.begin(), args.end());
    const std::string out = box.path("nobody.out"), err = box.path("nobody.err");
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::chdir("/") != 0) _exit(126);
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (o < 0 || e < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0) _exit(126);
      std::vector<char*> argv;
      for (auto& a : full) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      _exit(127);
    }
    int st = 0;
    ::waitpid(pid, &st, 0);
    ExitStatus r;
    r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    r.out = box.read("nobody.out");
    r.err = box.read("nobody.err");
    return r;
  };
  // The setting really is read-only for nobody: a write fails.
  const auto w = as_nobody({"cancel", "--db", box.db(), "1"});
  EXPECT_EQ(w.exit_code, 1) << w.out << w.err;
  for (const std::vector<std::string>& cmd : std::vector<std::vector<std::string>>{
           {"status", "--db", box.db()},
           {"query", "--db", box.db(), "--sql", "SELECT count(*) AS n FROM v_runs", "--format", "csv"},
           {"query", "--db", box.db()},
           {"show", "--db", box.db(), "1"},
           {"export", "--db", box.db()},
           {"check", "--db", box.db()}}) {
    const auto r = as_nobody(cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd[0] << ": " << r.err;
    EXPECT_FALSE(r.out.empty()) << cmd[0];
  }
  EXPECT_EQ(as_nobody({"query", "--db", box.db(), "--sql", "SELECT count(*) AS n FROM v_runs", "--format", "csv"}).out,
            "n\n2\n");
  EXPECT_EQ(file_bytes(box.db()), before);
  EXPECT_FALSE(std::filesystem::exists(box.db() + "-shm"));
}

// `query --sql` streams: a cross join with --max-rows 1e9 writes rows as it reads them (memory stays
// flat) and stops at --timeout-s with a clear error; the rows before the limit are already out.
TEST(Service, QueryStreamsRowsAndStopsACrossJoinAtTheTimeLimit) {
  Sandbox box;
  ASSERT_EQ(box.run({"init"}).exit_code, 0);
  const std::string cross =
      "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 100000) SELECT a.i, b.i FROM n a, n b";
  for (const char* format : {"csv", "table", "json"}) {
    const auto r = box.run({"query", "--sql", cross, "--max-rows", "1000000000", "--timeout-s", "1", "--format", format},
                           {}, 60);
    EXPECT_EQ(r.exit_code, 1) << format;
    EXPECT_NE(r.err.find("stopped after the time limit of 1 s"), std::string::npos) << r.err;
    EXPECT_GT(std::count(r.out.begin(), r.out.end(), '\n'), 2000) << format;  // written before the end
  }
  const auto ok = box.run({"query", "--sql", "SELECT 1 AS one; -- a comment", "--format", "csv"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.out, "one\n1\n");
}

// Control characters reach no terminal raw: the one table printer escapes them.
TEST(Service, TablesEscapeControlCharacters) {
  Sandbox box;
  ASSERT_EQ(box.run({"init"}).exit_code, 0);
  const auto r = box.run({"query", "--sql",
                          "SELECT char(27) || '[2J' || char(10) || 'forged' AS name, char(194, 155) || '31m' AS c1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos);
  EXPECT_EQ(r.out.find("\xc2\x9b"), std::string::npos);
  EXPECT_NE(r.out.find("\\x1b[2J\\nforged"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\\u009b31m"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2);  // header + one row
}

// A worker stopped by SIGTERM from outside (not by its supervisor) releases its job and exits
// 143; the supervisor reports it and starts a replacement while work remains, so the sweep is
// finished (before: exit 0, not replaced, the queue left with work).
TEST(Service, WorkerStoppedBySigtermFromOutsideIsReplaced) {
  Sandbox box;
  box.write("sweep.json", sweep("term1", {"slow fake:sleep=1"}, 4).dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const pid_t w = box.start({"work", "-j", "1", "--lease-s", "30", "--quiet"}, kFakeEnv, "w");
  std::int64_t worker_pid = 0;
  ASSERT_TRUE(Sandbox::wait_until([&] {
    worker_pid = box.scalar("SELECT coalesce(max(pid), 0) FROM attempts WHERE outcome = 'running'");
    return worker_pid != 0;
  }, 10));
  ::kill(static_cast<pid_t>(worker_pid), SIGTERM);
  const auto r = box.wait(w, 60, "w");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("stopped by signal 15"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("(1 restarted)"), std::string::npos) << r.out;
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 4);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'released'"), 1);
}

// A second Ctrl-C kills the workers: the message says so and how many running jobs were recorded
// as crash, which is what the database holds (before: "jobs were released").
TEST(Service, SecondInterruptReportsKilledWorkersAndRecordedJobs) {
  Sandbox box;
  // CPU-bound fake jobs (3e9 dependent iterations over 6 samples) look at the stop flag only every
  // few hundred milliseconds, so the second signal (100 ms after the first; two signals sent at
  // once would merge into one) finds the workers still running and kills them.
  box.write("sweep.json", sweep("int2", {"busy fake:work=3000"}, 4).dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  const pid_t w = box.start({"work", "-j", "2", "--lease-s", "30", "--quiet"}, kFakeEnv, "w");
  ASSERT_TRUE(Sandbox::wait_until([&] { return box.scalar("SELECT count(*) FROM jobs WHERE state='running'") == 2; }, 10));
  ::kill(w, SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(w, SIGINT);
  const auto r = box.wait(w, 30, "w");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("released back to the queue"), std::string::npos) << r.err;
  const std::regex said("workers were killed, ([0-9]+) running job\\(s\\) recorded as crash");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, said)) << r.err;
  EXPECT_EQ(std::stoll(m[1].str()), box.scalar("SELECT count(*) FROM attempts WHERE failure_class = 'crash'"));
  EXPECT_EQ(box.scalar("SELECT count(*) FROM attempts WHERE outcome = 'running'"), 0);
}

// Racing `work` processes each report the jobs their own workers finished; together, all of them.
TEST(Service, RacingWorkProcessesEachReportTheirOwnCount) {
  Sandbox box;
  box.write("sweep.json", sweep("race", {"a", "b"}, 30).dump());
  ASSERT_EQ(box.run({"submit", "sweep.json"}).exit_code, 0);
  std::vector<pid_t> pids;
  for (int i = 0; i < 3; ++i) pids.push_back(box.start({"work", "-j", "1", "--quiet"}, kFakeEnv, "r" + std::to_string(i)));
  std::int64_t total = 0;
  const std::regex said("work: ([0-9]+) jobs finished");
  for (int i = 0; i < 3; ++i) {
    const auto r = box.wait(pids[static_cast<std::size_t>(i)], 120, "r" + std::to_string(i));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, said)) << r.out;
    total += std::stoll(m[1].str());
  }
  EXPECT_EQ(total, 60);
  EXPECT_EQ(box.scalar("SELECT count(*) FROM jobs WHERE state = 'done'"), 60);
}

}  // namespace
}  // namespace sievebench::testing
