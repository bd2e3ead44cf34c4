// run-task on a manifest with the fake solver (jobs/execution/fake_run.h): every per-case outcome becomes its
// file, a re-started task skips what is recorded, the time-limit warning ends the task cleanly.
#include "jobs/execution/slurm/run_task.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>

#include "jobs/documents/example_scene.h"
#include "jobs/execution/fake_run.h"
#include "jobs/documents/scene_json.h"
#include "jobs/execution/slurm/manifest.h"
#include "jobs/execution/slurm/result_file.h"

namespace sievebench::jobs::slurm {
namespace {

namespace fs = std::filesystem;

struct RunTaskTest : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("sb_run_task_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::atomic<bool> warning{false};

  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  static nlohmann::json scene(const std::string& name) {
    nlohmann::json s = example_scene_json();
    s["name"] = name;
    s["run"]["simulated_time_s"] = 0.2;
    return canonical_scene(s);
  }
  fs::path write(const std::vector<std::pair<std::string, double>>& cases) {
    TaskManifest m;
    m.batch_id = "b";
    m.task_index = 0;
    m.result_dir = "results";  // relative to the shared directory `dir`
    int i = 0;
    for (const auto& [name, limit] : cases) {
      ++i;
      m.cases.push_back({i, 1, "k" + std::to_string(i), limit, scene(name)});
    }
    write_manifest(dir / "task_0.json", m);
    return dir / "task_0.json";
  }
  RunTaskOptions options() {
    RunTaskOptions o;
    o.shared_dir = dir;
    o.run = fake_run;
    o.solver_name = "fake";
    o.git_hash = "feedbeef";
    o.time_warning = &warning;
    return o;
  }
  ResultRead read(int i) { return read_case_result(dir / "results", "k" + std::to_string(i), 1); }
};

TEST_F(RunTaskTest, EveryCaseGetsItsFile) {
  nlohmann::json bad = scene("bad");
  bad["particles"]["classes"][0]["diameter_m"] = -1.0;
  const fs::path m = write({{"ok", 60.0}, {"x fake:unstable", 60.0}, {"x fake:throw", 60.0}, {"x fake:sleep=5", 0.05},
                            {"bad", 60.0}});
  // The scene of case 5 is broken after the manifest was written (run-task validates it).
  TaskManifest doc = read_manifest(m);
  doc.cases[4].scene = bad;
  write_manifest(m, doc);

  const RunTaskSummary sum = run_task(m, options());
  EXPECT_EQ(sum.cases, 5);
  EXPECT_EQ(sum.done, 1);
  EXPECT_EQ(sum.failed, 4);
  EXPECT_EQ(sum.exit_code(), 0);
  const ResultRead ok = read(1);
  ASSERT_EQ(ok.status, ResultStatus::ok) << ok.message;
  EXPECT_EQ(ok.result->solver, "fake");
  EXPECT_EQ(ok.result->solver_git_hash, "feedbeef");
  EXPECT_EQ(ok.result->job_id, 1);
  EXPECT_FALSE(ok.result->run.samples.empty());
  const std::vector<std::pair<int, db::FailureClass>> expected{
      {2, db::FailureClass::unstable}, {3, db::FailureClass::error}, {4, db::FailureClass::timeout}, {5, db::FailureClass::invalid_scene}};
  for (const auto& [i, cls] : expected) {
    const ResultRead r = read(i);
    ASSERT_EQ(r.status, ResultStatus::recorded_failure) << i << ": " << r.message;
    EXPECT_EQ(r.failure->failure_class, cls) << i << ": " << r.message;
  }
  EXPECT_NE(read(3).failure->message.find("fake solver error"), std::string::npos);
  EXPECT_NE(read(4).failure->message.find("wall-time limit 0.05 s exceeded"), std::string::npos);
  EXPECT_NE(read(5).failure->message.find("/particles/classes/0/diameter_m"), std::string::npos) << read(5).failure->message;

  // Started again (e.g. the task was requeued): nothing is run twice.
  const RunTaskSummary again = run_task(m, options());
  EXPECT_EQ(again.skipped, 5);
  EXPECT_EQ(again.done + again.failed, 0);
}

TEST_F(RunTaskTest, TimeWarningRecordsACleanTimeoutAndStops) {
  const fs::path m = write({{"a fake:sleep=0.2", 60.0}, {"b", 60.0}});
  warning = true;
  const RunTaskSummary sum = run_task(m, options());
  EXPECT_TRUE(sum.timed_out);
  EXPECT_EQ(sum.exit_code(), kCleanTimeoutExitCode);
  const ResultRead first = read(1);
  // The warning was already set before the first case: it never starts, and neither does the second.
  EXPECT_EQ(first.status, ResultStatus::not_done);
  EXPECT_EQ(read(2).status, ResultStatus::not_done);
}

TEST_F(RunTaskTest, TimeWarningDuringACaseRecordsItsTimeout) {
  const fs::path m = write({{"a fake:sleep=3", 60.0}, {"b", 60.0}});
  RunTaskOptions o = options();
  o.run = [this](const solver::Scene& s, const solver::RunHooks& h) {
    solver::RunHooks wrapped = h;
    int calls = 0;
    wrapped.on_progress = [&](const solver::Progress& p) {
      if (++calls == 3) warning = true;  // the USR1 handler, in the middle of the run
      return h.on_progress(p);
    };
    return fake_run(s, wrapped);
  };
  const RunTaskSummary sum = run_task(m, o);
  EXPECT_TRUE(sum.timed_out);
  const ResultRead first = read(1);
  ASSERT_EQ(first.status, ResultStatus::recorded_failure) << first.message;
  EXPECT_EQ(first.failure->failure_class, db::FailureClass::timeout);
  EXPECT_NE(first.failure->message.find("time-limit warning"), std::string::npos);
  EXPECT_EQ(read(2).status, ResultStatus::not_done);
}

// "resolution": "auto" runs on the node like in a local worker: the first case of a family runs the
// pilot, the next case of the same task reuses its choice; each result carries its record.
TEST_F(RunTaskTest, AutoResolutionRunsThePilotOncePerFamilyAndTravelsWithTheResult) {
  TaskManifest m;
  m.batch_id = "b";
  m.result_dir = "results";
  for (int i = 1; i <= 2; ++i) {
    nlohmann::json s = example_scene_json();
    s["run"]["simulated_time_s"] = 0.2;
    s["run"]["seed"] = i;
    s["run"]["resolution"] = {{"mode", "auto"}, {"tolerance_max_abs_delta_r", 0.02}, {"pilot_seeds", 2}};
    m.cases.push_back({i, 1, "k" + std::to_string(i), 60.0, canonical_scene(s)});
  }
  write_manifest(dir / "task_0.json", m);
  const RunTaskSummary sum = run_task(dir / "task_0.json", options());
  EXPECT_EQ(sum.done, 2);
  const ResultRead first = read(1), second = read(2);
  ASSERT_EQ(first.status, ResultStatus::ok) << first.message;
  ASSERT_EQ(second.status, ResultStatus::ok) << second.message;
  ASSERT_TRUE(first.result->resolution && second.result->resolution);
  EXPECT_EQ((*first.result->resolution)["source"], "pilot");
  EXPECT_GT((*first.result->resolution)["pilot_runs"].get<int>(), 0);
  EXPECT_EQ((*second.result->resolution)["pilot_runs"], 0);
  EXPECT_EQ((*second.result->resolution)["setting"], (*first.result->resolution)["setting"]);
  EXPECT_FALSE(read(1).result->run.samples.empty());
}

TEST_F(RunTaskTest, StoredStudyCannotBeReadOnTheNodeAndIsAFinalFailure) {
  TaskManifest m;
  m.batch_id = "b";
  m.result_dir = "results";
  nlohmann::json s = scene("study");
  s["run"]["resolution"] = {{"mode", "auto"}, {"study", "dt-study"}};
  m.cases.push_back({1, 1, "k1", 60.0, s});
  write_manifest(dir / "task_0.json", m);
  run_task(dir / "task_0.json", options());
  const ResultRead r = read(1);
  ASSERT_EQ(r.status, ResultStatus::recorded_failure) << r.message;
  EXPECT_EQ(r.failure->failure_class, db::FailureClass::error);
  EXPECT_FALSE(r.failure->retryable);
  EXPECT_NE(r.failure->message.find("resolution failed"), std::string::npos) << r.failure->message;
}

// A manifest that names a result directory outside the shared directory (absolute, with '..', or
// through a link planted in the shared directory) is refused before anything is written.
TEST_F(RunTaskTest, ResultDirectoryOutsideTheSharedDirectoryIsRefusedBeforeAnyWrite) {
  const fs::path shared = dir / "shared";
  fs::create_directories(shared);
  fs::create_directories(dir / "outside");
  RunTaskOptions o = options();
  o.shared_dir = shared;
  const std::string far = (fs::temp_directory_path() / ("sb_run_task_far_" + std::to_string(::getpid()))).string();
  fs::remove_all(far);
  fs::create_directory_symlink(dir / "outside", shared / "planted");
  for (const std::string& result_dir : {far + "/outside", std::string("../outside/r"), std::string("planted/r"),
                                        std::string("a/../../outside")}) {
    SCOPED_TRACE(result_dir);
    TaskManifest m;
    m.batch_id = "b";
    m.result_dir = "results";
    m.cases.push_back({1, 1, "k1", 60.0, scene("ok")});
    nlohmann::json doc = manifest_to_json(m);
    doc["result_dir"] = result_dir;  // as a hostile or broken service would write it
    std::ofstream(dir / "task_0.json") << doc.dump();
    EXPECT_THROW(run_task(dir / "task_0.json", o), std::runtime_error);
    EXPECT_FALSE(fs::exists(far));
    EXPECT_TRUE(fs::is_empty(dir / "outside"));
    EXPECT_EQ(std::distance(fs::directory_iterator(shared), {}), 1);  // only the planted link
  }
}

// Links planted at the names of the case files (and at the old fixed temporary name) are replaced,
// never written through: the victim file keeps its content.
TEST_F(RunTaskTest, PlantedLinksAtResultNamesAreNotFollowed) {
  const fs::path m = write({{"ok", 60.0}, {"x fake:unstable", 60.0}});
  fs::create_directories(dir / "results");
  std::ofstream(dir / "victim") << "precious";
  for (const char* name : {"k1.1.json", "k1.1.json.tmp", "k1.1.done", "k2.1.failed"}) {
    fs::create_symlink(dir / "victim", dir / "results" / name);
  }
  const RunTaskSummary sum = run_task(m, options());
  EXPECT_EQ(sum.done, 1);
  EXPECT_EQ(sum.failed, 1);
  std::ifstream victim(dir / "victim");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(victim), {}), "precious");
  EXPECT_EQ(read(1).status, ResultStatus::ok) << read(1).message;
  EXPECT_EQ(read(2).status, ResultStatus::recorded_failure) << read(2).message;
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir / "results" / "k1.1.json")));
}

}  // namespace
}  // namespace sievebench::jobs::slurm
