#include "jobs/execution/submit.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "db/job_listing.h"
#include "db/sqlite.h"
#include "db/sweep_store.h"
#include "jobs/documents/example_scene.h"
#include "jobs/io/problem.h"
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
  SubmitOptions append;
  append.dry_run = true;
  append.append = true;
  const SubmitReport r = submit_sweep(bigger, tmp.dir(), tmp.path(), append, clock);
  EXPECT_FALSE(r.sweep_created);
  EXPECT_TRUE(r.appended);
  EXPECT_EQ(r.n_jobs, 8);
  EXPECT_EQ(r.n_existing, 6);
  EXPECT_EQ(r.n_new, 2);
  EXPECT_EQ(file_bytes(tmp.path()), before);
  db::Connection c = tmp.open();
  EXPECT_EQ(db::list_jobs(c).size(), 6u);
}

std::vector<Problem> submit_problems(const nlohmann::json& doc, const std::string& dir, const std::string& db_path,
                                     const SubmitOptions& options = {}) {
  try {
    submit_sweep(doc, dir, db_path, options, FakeClock{});
  } catch (const ProblemsError& e) {
    return e.problems();
  }
  return {};
}

bool has_pointer(const std::vector<Problem>& problems, const std::string& pointer) {
  for (const Problem& p : problems) {
    if (p.pointer == pointer) return true;
  }
  return false;
}

std::string checkpointed_bytes(db::testing::TempDb& tmp) {
  { db::Connection c = tmp.open(); c.exec("PRAGMA wal_checkpoint(TRUNCATE)"); }
  return file_bytes(tmp.path());
}

// A changed spec under the same name used to join the old sweep silently (exit 0), its priority,
// budgets and models ignored and the stored spec left as it was.
TEST(SubmitIdentity, ChangedSpecUnderTheSameNameIsAnErrorNamingEveryDifference) {
  db::testing::TempDb tmp;
  submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), false, FakeClock{});
  const std::string before = checkpointed_bytes(tmp);
  nlohmann::json changed = sweep_doc();
  changed["base"]["deck"]["inclination_deg"] = 5;
  changed["axes"][0]["values"] = {20, 25, 35};
  changed["priority"] = 3;
  changed["max_attempts"] = 5;
  changed["fit_models"] = {"first_order"};
  for (bool dry_run : {false, true}) {
    SubmitOptions options;
    options.dry_run = dry_run;
    const std::vector<Problem> problems = submit_problems(changed, tmp.dir(), tmp.path(), options);
    ASSERT_FALSE(problems.empty());
    EXPECT_EQ(problems[0].pointer, "/name");
    EXPECT_NE(problems[0].message.find("--as"), std::string::npos) << problems[0].message;
    EXPECT_TRUE(has_pointer(problems, "/base/deck/inclination_deg"));
    EXPECT_TRUE(has_pointer(problems, "/axes/0/values/2"));
    EXPECT_TRUE(has_pointer(problems, "/priority"));
    EXPECT_TRUE(has_pointer(problems, "/max_attempts"));
    EXPECT_TRUE(has_pointer(problems, "/fit_models"));
    EXPECT_EQ(problems.size(), 6u);
  }
  EXPECT_EQ(file_bytes(tmp.path()), before);
  // The same spec spelled differently (defaults written out, values as floats) is the same sweep.
  nlohmann::json same = sweep_doc();
  same["axes"][0]["values"] = {20.0, 25.0, 30.0};
  same["mode"] = "grid";
  same["priority"] = 0;
  const SubmitReport again = submit_sweep(same, tmp.dir(), tmp.path(), false, FakeClock{});
  EXPECT_EQ(again.n_new, 0);
  EXPECT_EQ(again.n_existing, 6);
}

// Resubmitting after editing the base file mixed two scenes in one sweep with identical axis values.
TEST(SubmitIdentity, EditedBaseFileIsADifferenceOfTheBaseScene) {
  db::testing::TempDb tmp;
  nlohmann::json scene = example_scene_json();
  std::ofstream(tmp.dir() + "/scene.json") << scene.dump();
  nlohmann::json doc = sweep_doc();
  doc.erase("base");
  doc["base_file"] = "scene.json";
  submit_sweep(doc, tmp.dir(), tmp.path(), false, FakeClock{});
  scene["motion"]["amplitude_m"] = 0.0015;
  std::ofstream(tmp.dir() + "/scene.json", std::ios::trunc) << scene.dump();
  const std::vector<Problem> problems = submit_problems(doc, tmp.dir(), tmp.path());
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[1].pointer, "/base/motion/amplitude_m");
  EXPECT_NE(problems[1].message.find("stored 0.002, given 0.0015"), std::string::npos) << problems[1].message;
  SubmitOptions append;
  append.append = true;
  const std::vector<Problem> refused = submit_problems(doc, tmp.dir(), tmp.path(), append);
  ASSERT_EQ(refused.size(), 2u);
  EXPECT_NE(refused[0].message.find("adds only axis values and seeds"), std::string::npos) << refused[0].message;
  db::Connection c = tmp.open();
  EXPECT_EQ(db::list_jobs(c).size(), 6u);
}

TEST(SubmitIdentity, AsNameStoresANewVersionAndLeavesTheOldSweepAlone) {
  db::testing::TempDb tmp;
  const SubmitReport first = submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), false, FakeClock{});
  nlohmann::json changed = sweep_doc();
  changed["base"]["deck"]["inclination_deg"] = 5;
  SubmitOptions as;
  as.as_name = "s-v2";
  const SubmitReport second = submit_sweep(changed, tmp.dir(), tmp.path(), as, FakeClock{});
  EXPECT_TRUE(second.sweep_created);
  EXPECT_EQ(second.sweep_name, "s-v2");
  EXPECT_NE(second.sweep_id, first.sweep_id);
  EXPECT_EQ(second.n_new, 6);
  db::Connection c = tmp.open();
  EXPECT_EQ(db::list_jobs(c, {first.sweep_id, std::nullopt}).size(), 6u);
  EXPECT_EQ(db::list_jobs(c, {second.sweep_id, std::nullopt}).size(), 6u);
  const auto v2 = db::find_sweep(c, "s-v2");
  ASSERT_TRUE(v2);
  EXPECT_EQ(nlohmann::json::parse(v2->spec_json)["name"], "s-v2");
  EXPECT_EQ(nlohmann::json::parse(v2->spec_json)["base"]["deck"]["inclination_deg"], 5);
  // The new version is itself pinned: the unchanged document under --as s-v2 conflicts with it.
  EXPECT_TRUE(has_pointer(submit_problems(sweep_doc(), tmp.dir(), tmp.path(), as), "/base/deck/inclination_deg"));
  as.as_name = "";
  EXPECT_TRUE(has_pointer(submit_problems(sweep_doc(), tmp.dir(), tmp.path(), as), "/name"));
}

TEST(SubmitIdentity, AppendGrowsAxesAndSeedsAndSaysWhatItIgnores) {
  db::testing::TempDb tmp;
  const SubmitReport first = submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), false, FakeClock{});
  nlohmann::json more = sweep_doc();
  more["axes"][0]["values"] = {30, 35};
  more["seeds"] = {2, 3};
  more["priority"] = 9;
  SubmitOptions append;
  append.append = true;
  const SubmitReport r = submit_sweep(more, tmp.dir(), tmp.path(), append, FakeClock{});
  EXPECT_TRUE(r.appended);
  EXPECT_EQ(r.sweep_id, first.sweep_id);
  EXPECT_EQ(r.n_jobs, 12);  // {20, 25, 30, 35} x seeds {1, 2, 3}
  EXPECT_EQ(r.n_new, 6);
  EXPECT_EQ(r.n_existing, 6);
  ASSERT_EQ(r.ignored.size(), 1u);
  EXPECT_EQ(r.ignored[0], "/priority: stored 0, given 9");
  db::Connection c = tmp.open();
  const auto row = db::find_sweep(c, "s");
  const nlohmann::json stored = nlohmann::json::parse(row->spec_json);
  EXPECT_EQ(stored["axes"][0]["values"], nlohmann::json({20, 25, 30, 35}));
  EXPECT_EQ(stored["seeds"], nlohmann::json({1, 2, 3}));
  EXPECT_EQ(stored["priority"], 0);
  EXPECT_EQ(row->spec_sha, r.spec_sha);
  // The grown spec is what the name pins now: the original file differs from it ...
  EXPECT_TRUE(has_pointer(submit_problems(sweep_doc(), tmp.dir(), tmp.path()), "/axes/0/values"));
  // ... and appending it again adds nothing.
  const SubmitReport again = submit_sweep(sweep_doc(), tmp.dir(), tmp.path(), append, FakeClock{});
  EXPECT_EQ(again.n_new, 0);
  EXPECT_EQ(again.n_jobs, 12);
  EXPECT_EQ(db::list_jobs(c).size(), 12u);
}

TEST(SubmitIdentity, ZipAppendAddsWholePoints) {
  db::testing::TempDb tmp;
  nlohmann::json doc = sweep_doc();
  doc["mode"] = "zip";
  doc["axes"] = {{{"path", "/motion/frequency_hz"}, {"values", {20, 25}}},
                 {{"path", "/motion/amplitude_m"}, {"values", {0.001, 0.002}}}};
  doc["seeds"] = {1};
  submit_sweep(doc, tmp.dir(), tmp.path(), false, FakeClock{});
  doc["axes"][0]["values"] = {25, 30};
  doc["axes"][1]["values"] = {0.002, 0.003};
  SubmitOptions append;
  append.append = true;
  const SubmitReport r = submit_sweep(doc, tmp.dir(), tmp.path(), append, FakeClock{});
  EXPECT_EQ(r.n_points, 3u);  // (20, 1 mm), (25, 2 mm), (30, 3 mm)
  EXPECT_EQ(r.n_new, 1);
  // A point that reuses one axis value with another partner cannot be a zip point of unique values.
  doc["axes"][0]["values"] = {20};
  doc["axes"][1]["values"] = {0.004};
  EXPECT_FALSE(submit_problems(doc, tmp.dir(), tmp.path(), append).empty());
}

// A sweep stored by an older version kept its document as given; with base_file its base is unknown.
TEST(SubmitIdentity, OlderRowWithBaseFileOnlyAcceptsTheSameDocument) {
  db::testing::TempDb tmp;
  std::ofstream(tmp.dir() + "/scene.json") << example_scene_json().dump();
  nlohmann::json doc = sweep_doc();
  doc.erase("base");
  doc["base_file"] = "scene.json";
  submit_sweep(doc, tmp.dir(), tmp.path(), false, FakeClock{});
  {
    db::Connection c = tmp.open();
    db::Statement st = c.prepare("UPDATE sweeps SET spec_json = ?1, spec_sha = 'old'");
    st.bind_all(doc.dump());
    st.run();
  }
  const SubmitReport same = submit_sweep(doc, tmp.dir(), tmp.path(), false, FakeClock{});
  EXPECT_EQ(same.n_new, 0);
  nlohmann::json more = doc;
  more["seeds"] = {1, 2, 3};
  const std::vector<Problem> problems = submit_problems(more, tmp.dir(), tmp.path());
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].message.find("older version"), std::string::npos) << problems[0].message;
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
