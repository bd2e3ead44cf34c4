// Shared settle end to end: a job started from its group's bed gives bitwise the residual curve and
// passages of the same job settling itself (another member of the group settled, at another deck
// speed), the bed carries the job's own speed limit, a bed that lost particles is refused, and two
// workers on one database run one settle per group, store every run with its group, and fail the
// jobs of a settle that fails with the reason.
#include "jobs/execution/shared_settle.h"

#include <gtest/gtest.h>

#include <sstream>
#include <thread>

#include "db/job_queue.h"
#include "db/result_store.h"
#include "db/settle_store.h"
#include "jobs/documents/scene_json.h"
#include "jobs/documents/settle_group.h"
#include "jobs/execution/attempt.h"
#include "jobs/execution/fake_run.h"
#include "jobs/execution/submit.h"
#include "jobs/execution/worker.h"
#include "jobs/io/canonical.h"
#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/saved_state.h"
#include "tests/db/temp_db.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

// 200 monodisperse 3 mm spheres with friction on a 60 x 60 mm plate of 5 mm holes: settled for
// 0.05 s, shaken for 0.06 s, so that some pass and some stay.
solver::Scene bed_scene(double frequency_hz, double amplitude_m) {
  solver::Scene s = solver::testing::base_scene();
  s.run.threads = 1;
  s.particles.classes[0].count = 200;
  s.particles.packing = solver::RandomPacking{0.5e-3, 0.012, 0.05e-3, 100000};
  s.motion = solver::LinearMotion{frequency_hz, amplitude_m, 0.7853981633974483};
  s.run.settle_time_s = 0.05;
  s.run.simulated_time_s = 0.06;
  s.run.output_interval_s = 0.005;
  return s;
}

std::string text_of(const solver::Scene& s) { return canonical_dump(scene_to_json(s)); }

struct SharedSettleTest : ::testing::Test {
  FakeClock clock{1.0e9};
  AttemptContext context(const db::ClaimedJob::Bed* bed = nullptr) {
    AttemptContext c;
    c.run = [](const solver::Scene& s, const solver::RunHooks& h) { return solver::run(s, h); };
    c.clock = &clock;
    c.bed = bed;
    return c;
  }
  db::ClaimedJob::Bed settle(const solver::Scene& s) {
    const SettleOutcome o = run_settle_attempt(text_of(s), context());
    if (!std::holds_alternative<SettleRun>(o)) {
      ADD_FAILURE() << "the settle failed: " << std::get<AttemptFailure>(o).message;
      return {};
    }
    EXPECT_GT(std::get<SettleRun>(o).steps, 0);
    return {settle_group_key(scene_to_json(s)), std::get<SettleRun>(o).text};
  }
  solver::RunResult run(const solver::Scene& s, const db::ClaimedJob::Bed* bed) {
    const AttemptOutcome o = run_attempt(text_of(s), context(bed));
    if (!std::holds_alternative<AttemptRun>(o)) {
      ADD_FAILURE() << "the run failed: " << std::get<AttemptFailure>(o).message;
      return {};
    }
    return std::get<AttemptRun>(o).result;
  }
};

TEST_F(SharedSettleTest, AJobFromTheSharedBedIsBitwiseTheJobThatSettlesItself) {
  const solver::Scene settler = bed_scene(20.0, 1.5e-3);  // the group's member of lowest deck speed
  const solver::Scene job = bed_scene(30.0, 2.5e-3);
  ASSERT_EQ(settle_group_key(scene_to_json(settler)), settle_group_key(scene_to_json(job)));
  const db::ClaimedJob::Bed bed = settle(settler);
  const solver::RunResult own = run(job, nullptr);
  const solver::RunResult shared = run(job, &bed);
  EXPECT_GT(own.diagnostics.settle_steps, 0);
  EXPECT_EQ(shared.diagnostics.settle_steps, 0);  // the settle was not repeated
  ASSERT_EQ(own.stop_reason, solver::StopReason::completed);
  ASSERT_EQ(shared.stop_reason, solver::StopReason::completed);
  ASSERT_EQ(own.classes.size(), shared.classes.size());
  EXPECT_EQ(own.classes[0].initial_count, shared.classes[0].initial_count);
  EXPECT_EQ(own.classes[0].initial_mass_kg, shared.classes[0].initial_mass_kg);
  ASSERT_GT(own.passages.size(), 0u);                                          // something passed
  ASSERT_LT(own.samples.back().count[0], own.classes[0].initial_count);
  ASSERT_GT(own.samples.back().count[0], 0);                                   // and something stayed
  ASSERT_EQ(own.samples.size(), shared.samples.size());
  for (std::size_t i = 0; i < own.samples.size(); ++i) {
    EXPECT_EQ(own.samples[i].t_s, shared.samples[i].t_s);
    EXPECT_EQ(own.samples[i].mass_kg, shared.samples[i].mass_kg) << "t = " << own.samples[i].t_s;
    EXPECT_EQ(own.samples[i].count, shared.samples[i].count);
    EXPECT_EQ(own.samples[i].kinetic_energy_j, shared.samples[i].kinetic_energy_j) << "t = " << own.samples[i].t_s;
  }
  ASSERT_EQ(own.passages.size(), shared.passages.size());
  for (std::size_t i = 0; i < own.passages.size(); ++i) {
    EXPECT_EQ(own.passages[i].particle_id, shared.passages[i].particle_id);
    EXPECT_EQ(own.passages[i].t_s, shared.passages[i].t_s);
    EXPECT_EQ(own.passages[i].deck_contacts, shared.passages[i].deck_contacts);
  }
  EXPECT_EQ(own.diagnostics.max_overlap_ratio, shared.diagnostics.max_overlap_ratio);
}

TEST_F(SharedSettleTest, TheBedCarriesTheJobsOwnSpeedLimit) {
  const solver::Scene settler = bed_scene(20.0, 1.5e-3);
  const solver::Scene job = bed_scene(30.0, 2.5e-3);
  const db::ClaimedJob::Bed bed = settle(settler);
  std::istringstream in(bed.text);
  const solver::SavedState stored = solver::read_saved_state(in, "bed");
  const solver::Scene started = with_shared_bed(job, bed);
  const auto& packing = std::get<solver::StatePacking>(started.particles.packing);
  solver::Engine own(job, solver::initial_particles(job));
  own.prepare();
  EXPECT_EQ(packing.state.speed_limit_m_s, own.speed_limit());
  EXPECT_GT(packing.state.speed_limit_m_s, stored.speed_limit_m_s);  // 30 Hz x 2.5 mm shakes faster
  EXPECT_EQ(started.run.settle_time_s, 0.0);
  solver::SavedState rest = packing.state;
  rest.speed_limit_m_s = stored.speed_limit_m_s;
  EXPECT_TRUE(rest == stored);  // nothing else changed
  // A bed that is not a settle-phase state text is an error naming the group.
  db::ClaimedJob::Bed broken = bed;
  broken.text = "SECRET-TOKEN\n";
  try {
    with_shared_bed(job, broken);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("shared bed of group " + bed.group_hash.substr(0, 12), 0), 0u) << e.what();
    EXPECT_EQ(std::string(e.what()).find("SECRET"), std::string::npos);
  }
}

TEST_F(SharedSettleTest, ABedThatLostAParticleIsNotShared) {
  const solver::Scene s = bed_scene(20.0, 1.5e-3);
  const db::ClaimedJob::Bed bed = settle(s);
  std::istringstream in(bed.text);
  solver::SavedState st = solver::read_saved_state(in, "bed");
  EXPECT_FALSE(unshareable_bed(s, st).has_value());
  st.spheres.pop_back();
  --st.free_spheres;
  const std::optional<std::string> why = unshareable_bed(s, st);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(why->rfind("1 of 200 particles left the deck during the settle", 0), 0u) << *why;
}

// --- two workers on one database ------------------------------------------------------------------

json sweep_doc(const std::string& name, const std::string& settle) {
  json base = scene_to_json(bed_scene(20.0, 1.5e-3));
  return {{"name", name},
          {"base", base},
          {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {30, 20, 25}}}}},
          {"fit_models", {"first_order"}},
          {"settle", settle}};
}

WorkerOptions worker_options(const std::string& id) {
  WorkerOptions o;
  o.identity = db::testing::worker(id);
  o.lease_s = 60.0;
  o.idle_poll_s = 0.01;
  o.fit_after_run = false;
  return o;
}

void run_two_workers(const std::string& db_path, RunFunction run) {
  auto one = [&](const std::string& id) {
    db::Connection conn = db::Connection::open(db_path);
    const SystemClock clock;
    Worker w(conn, clock, run, worker_options(id));
    w.run_loop();
  };
  std::thread a(one, "w1"), b(one, "w2");
  a.join();
  b.join();
}

TEST(SharedSettleWorkers, TwoWorkersSettleOncePerGroupAndMatchTheOwnSettleSweep) {
  db::testing::TempDb tmp;
  const SystemClock clock;
  submit_sweep(sweep_doc("shared", "shared"), {}, tmp.path(), false, clock);
  submit_sweep(sweep_doc("own", "own"), {}, tmp.path(), false, clock);
  RunFunction dem = [](const solver::Scene& s, const solver::RunHooks& h) { return solver::run(s, h); };
  run_two_workers(tmp.path(), dem);
  db::Connection c = tmp.open();
  EXPECT_EQ(db::counts_by_state(c).done, 6);
  const std::vector<db::SettleRow> settles = db::list_settles(c);
  ASSERT_EQ(settles.size(), 1u);  // three operating points, one packing
  EXPECT_EQ(settles[0].state, db::SettleState::done);
  EXPECT_EQ(settles[0].attempt, 1);
  EXPECT_EQ(settles[0].n_jobs, 3);
  EXPECT_GT(settles[0].settle_wall_s.value_or(0.0), 0.0);
  // Each shared run records its group; each own run none; the residuals agree bit for bit.
  const std::string group = settles[0].group_hash;
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(*) FROM runs WHERE settle_group = '" + group + "'"), 3);
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(*) FROM runs WHERE settle_group IS NULL AND settle_steps > 0"), 3);
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(*) FROM runs WHERE settle_group IS NOT NULL AND settle_steps = 0"), 3);
  db::Statement pairs = c.prepare(
      "SELECT rs.id, ro.id FROM runs rs JOIN jobs js ON js.id = rs.job_id JOIN sweeps ss ON ss.id = js.sweep_id"
      " JOIN jobs jo ON jo.case_key = js.case_key JOIN sweeps so ON so.id = jo.sweep_id JOIN runs ro ON ro.job_id = jo.id"
      " WHERE ss.name = 'shared' AND so.name = 'own'");
  int compared = 0;
  while (pairs.step()) {
    const auto shared = db::load_residual_curves(c, db::RunId{pairs.column_int64(0)});
    const auto own = db::load_residual_curves(c, db::RunId{pairs.column_int64(1)});
    ASSERT_EQ(shared.size(), own.size());
    for (std::size_t k = 0; k < own.size(); ++k) {
      EXPECT_EQ(shared[k].t_s, own[k].t_s);
      EXPECT_EQ(shared[k].mass_kg, own[k].mass_kg);
      EXPECT_EQ(shared[k].count, own[k].count);
    }
    ++compared;
  }
  EXPECT_EQ(compared, 3);  // same case keys: "settle" is a sweep key, not part of the scene
}

TEST(SharedSettleWorkers, AFailedSettleFailsItsJobsWithTheReason) {
  db::testing::TempDb tmp;
  const SystemClock clock;
  json doc = sweep_doc("shared", "shared");
  doc["max_attempts"] = 1;
  submit_sweep(doc, {}, tmp.path(), false, clock);
  // The test double never reaches a settled state: the settle ends without a bed (not retried).
  run_two_workers(tmp.path(), fake_run);
  db::Connection c = tmp.open();
  EXPECT_EQ(db::counts_by_state(c).failed, 3);
  const std::vector<db::SettleRow> settles = db::list_settles(c);
  ASSERT_EQ(settles.size(), 1u);
  EXPECT_EQ(settles[0].state, db::SettleState::failed);
  EXPECT_EQ(settles[0].last_error, "the settle ended without a bed");
  for (const db::FailedJob& j : db::list_failed(c)) {
    EXPECT_EQ(j.last_error, "shared settle of group " + settles[0].group_hash.substr(0, 12) +
                                " failed: the settle ended without a bed");
    EXPECT_EQ(j.failure_class, "error");
  }
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(*) FROM runs"), 0);
}

TEST(SharedSettleWorkers, ASettleWhoseWorkerDiedIsSettledAgainAfterItsLease) {
  db::testing::TempDb tmp;
  FakeClock clock{1.0e9};
  submit_sweep(sweep_doc("shared", "shared"), {}, tmp.path(), false, clock);
  db::Connection c = tmp.open();
  // A worker claims the settle and dies without a word.
  const std::optional<db::ClaimedWork> dead = db::claim_work(c, db::testing::worker("dead"), 60.0, clock.now_s());
  ASSERT_TRUE(dead && std::holds_alternative<db::ClaimedSettle>(*dead));
  clock.advance(61.0);
  RunFunction dem = [](const solver::Scene& s, const solver::RunHooks& h) { return solver::run(s, h); };
  Worker w(c, clock, dem, worker_options("w2"));
  const WorkerSummary sum = w.run_loop();
  EXPECT_EQ(sum.settles_done, 1);
  EXPECT_EQ(sum.done, 3);
  const std::vector<db::SettleRow> settles = db::list_settles(c);
  ASSERT_EQ(settles.size(), 1u);
  EXPECT_EQ(settles[0].state, db::SettleState::done);
  EXPECT_EQ(settles[0].attempt, 2);
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(*) FROM runs WHERE settle_group IS NOT NULL"), 3);
}

}  // namespace
}  // namespace sievebench::jobs
