#include "jobs/submit.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "db/job_listing.h"
#include "db/sqlite.h"
#include "jobs/example_scene.h"
#include "jobs/problem.h"
#include "tests/db/temp_db.h"

namespace sievebench::jobs {
namespace {

nlohmann::json sweep_doc(const std::string& name = "s") {
  return {{"name", name},
          {"base", example_scene_json()},
          {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {20, 25, 30}}}}},
          {"seeds", {1, 2}}};
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Submit, InsertsEveryJobOnceAndResubmitAddsNothing) {
  db::testing::TempDb tmp;
  const FakeClock clock;
  const SubmitReport a = submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), false, clock);
  EXPECT_EQ(a.n_jobs, 6);
  EXPECT_EQ(a.n_points, 3u);
  EXPECT_EQ(a.n_new, 6);
  EXPECT_EQ(a.n_existing, 0);
  EXPECT_TRUE(a.sweep_created);
  ASSERT_TRUE(a.sweep_id.has_value());
  const SubmitReport b = submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), false, clock);
  EXPECT_EQ(b.n_new, 0);
  EXPECT_EQ(b.n_existing, 6);
  EXPECT_FALSE(b.sweep_created);
  EXPECT_EQ(b.sweep_id, a.sweep_id);
  db::Connection c = tmp.open();
  EXPECT_EQ(db::list_jobs(c).size(), 6u);
}

TEST(Submit, DryRunWritesNothingAndDoesNotCreateTheFile) {
  db::testing::TempDb tmp;
  const FakeClock clock;
  const SubmitReport r = submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), true, clock);
  EXPECT_TRUE(r.dry_run);
  EXPECT_EQ(r.n_new, 6);
  EXPECT_FALSE(std::filesystem::exists(tmp.path()));
}

TEST(Submit, DryRunAgainstExistingSweepCountsPresentJobsAndLeavesTheFileAlone) {
  db::testing::TempDb tmp;
  const FakeClock clock;
  submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), false, clock);
  { db::Connection c = tmp.open(); c.exec("PRAGMA wal_checkpoint(TRUNCATE)"); }
  const std::string before = file_bytes(tmp.path());
  nlohmann::json bigger = sweep_doc();
  bigger["axes"][0]["values"] = {20, 25, 30, 35};
  const SubmitReport r = submit_sweep(bigger, tmp.dir(), tmp.path(), true, clock);
  EXPECT_FALSE(r.sweep_created);
  EXPECT_EQ(r.n_jobs, 8);
  EXPECT_EQ(r.n_existing, 6);
  EXPECT_EQ(r.n_new, 2);
  EXPECT_EQ(file_bytes(tmp.path()), before);
  db::Connection c = tmp.open();
  EXPECT_EQ(db::list_jobs(c).size(), 6u);
}

TEST(Submit, InvalidSweepThrowsAllProblemsAndNeverCreatesTheDatabase) {
  db::testing::TempDb tmp;
  const FakeClock clock;
  nlohmann::json doc = sweep_doc();
  doc["axes"][0]["values"] = {20, -5};       // expanded case with a negative frequency
  doc["bogus"] = 1;                           // unknown key
  try {
    submit_sweep(doc, tmp.dir(), tmp.path(), false, clock);
    FAIL() << "expected ProblemsError";
  } catch (const ProblemsError& e) {
    bool unknown = false;
    for (const Problem& p : e.problems()) unknown = unknown || p.pointer == "/bogus";
    EXPECT_TRUE(unknown) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(tmp.path()));
  doc.erase("bogus");
  try {
    submit_sweep(doc, tmp.dir(), tmp.path(), false, clock);
    FAIL() << "expected ProblemsError";
  } catch (const ProblemsError& e) {
    ASSERT_FALSE(e.problems().empty());
    EXPECT_NE(e.problems()[0].pointer.find("/motion/frequency_hz"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(tmp.path()));
}

TEST(Submit, SyntaxErrorInFileIsAProblem) {
  db::testing::TempDb tmp;
  const std::string file = tmp.dir() + "/bad.json";
  std::ofstream(file) << "{\"name\": \"x\",, }";
  EXPECT_THROW(submit_sweep_file(file, tmp.path(), false, FakeClock{}), ProblemsError);
  EXPECT_FALSE(std::filesystem::exists(tmp.path()));
  EXPECT_THROW(submit_sweep_file(tmp.dir() + "/missing.json", tmp.path(), false, FakeClock{}), std::runtime_error);
}

}  // namespace
}  // namespace sievebench::jobs
