// Worker with a FakeClock and a test double behind the run interface: every path of the state
// machine without sleeping and without the DEM solver.
#include "jobs/execution/worker.h"

#include <gtest/gtest.h>

#include <new>

#include "db/fit_store.h"
#include "db/job_queue.h"
#include "db/report_queries.h"
#include "db/result_store.h"
#include "db/sweep_store.h"
#include "jobs/io/canonical.h"
#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"
#include "tests/db/temp_db.h"
#include "tests/support/class_summary.h"

namespace sievebench::jobs {
namespace {

using db::testing::TempDb;

constexpr double kLease_s = 30.0;

using sievebench::testing::sphere_class;

solver::RunResult result_for(const solver::Scene& scene) {
  solver::RunResult r;
  for (const auto& c : scene.particles.classes) r.classes.push_back(sphere_class(c.name, c.diameter_m, 1e-4, 10, 1e-3));
  for (int i = 0; i < 3; ++i) {
    solver::ResidualSample s;
    s.t_s = 0.1 * i;
    for (std::size_t k = 0; k < r.classes.size(); ++k) {
      s.mass_kg.push_back(1e-3 - 1e-4 * i);
      s.count.push_back(10 - i);
    }
    r.samples.push_back(s);
  }
  r.diagnostics.steps = 300;
  return r;
}

struct Fixture : ::testing::Test {
  TempDb tmp;
  db::Connection c = tmp.open_migrated();
  FakeClock clock{1.0e9};
  std::atomic<bool> stop{false};

  db::SweepId add_sweep(int n_jobs, std::optional<double> time_limit_s = std::nullopt,
                        const std::string& params = {}) {
    db::SweepSpec s = db::testing::make_sweep("sweep", 3);
    s.time_limit_s = time_limit_s;
    const std::string scene = params.empty() ? canonical_dump(canonical_scene(example_scene_json())) : params;
    std::vector<db::NewJob> jobs;
    for (int i = 0; i < n_jobs; ++i) {
      db::NewJob j;
      j.case_key = "k" + std::to_string(i);
      j.params_json = scene;
      j.seed = i + 1;
      jobs.push_back(j);
    }
    return db::insert_sweep(c, s, jobs, clock.now_s()).sweep_id;
  }

  WorkerOptions options(const std::string& id = "w1") {
    WorkerOptions o;
    o.identity = db::testing::worker(id);
    o.lease_s = kLease_s;
    o.retry_delay_s = 7.0;
    return o;
  }

  db::ClaimedJob claim(const std::string& id = "w1") {
    auto j = db::claim_next(c, db::testing::worker(id), kLease_s, clock.now_s());
    if (!j) throw std::runtime_error("nothing to claim");
    return *j;
  }

  db::JobDetail detail(db::JobId id) { return *db::job_detail(c, id); }
};

TEST_F(Fixture, SuccessfulRunIsStoredAndHeartbeatsRenewTheLease) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  std::vector<double> leases;
  auto run = [&](const solver::Scene& scene, const solver::RunHooks& hooks) {
    for (int i = 0; i < 4; ++i) {
      clock.advance(kLease_s / 2.0);  // past lease/3: every call heartbeats
      solver::Progress p;
      p.fraction = 0.25 * (i + 1);
      EXPECT_TRUE(hooks.on_progress(p));
      leases.push_back(*detail(job.id).job.leased_until);
    }
    return result_for(scene);
  };
  Worker w(c, clock, run, options());
  const JobReport rep = w.process_job(job);
  EXPECT_EQ(rep.outcome, JobOutcome::done) << rep.message;
  // Without heartbeats the lease would have ended 2 lease lengths before the run did.
  ASSERT_EQ(leases.size(), 4u);
  for (std::size_t i = 0; i < leases.size(); ++i) {
    EXPECT_DOUBLE_EQ(leases[i], 1.0e9 + kLease_s / 2.0 * static_cast<double>(i + 1) + kLease_s);
  }
  const db::JobDetail d = detail(job.id);
  EXPECT_EQ(d.job.state, db::JobState::done);
  ASSERT_TRUE(d.run.has_value());
  EXPECT_EQ(d.run->stop_reason, "completed");
  EXPECT_EQ(d.run->n_steps, 300);
  ASSERT_EQ(d.attempts.size(), 1u);
  EXPECT_EQ(d.attempts[0].outcome, db::AttemptOutcome::done);
  EXPECT_EQ(db::load_residual_curves(c, d.run->id).size(), 3u);
}

TEST_F(Fixture, TimeLimitEndsTheRunAsTimeoutWithoutRetry) {
  add_sweep(1, 100.0);
  const db::ClaimedJob job = claim();
  bool stopped = false;
  auto run = [&](const solver::Scene& scene, const solver::RunHooks& hooks) {
    solver::RunResult r = result_for(scene);
    for (int i = 0; i < 50 && !stopped; ++i) {
      clock.advance(5.0);
      stopped = !hooks.on_progress({});
    }
    r.stop_reason = stopped ? solver::StopReason::stopped_by_hook : solver::StopReason::completed;
    return r;
  };
  Worker w(c, clock, run, options());
  const JobReport rep = w.process_job(job);
  EXPECT_TRUE(stopped);
  EXPECT_EQ(rep.outcome, JobOutcome::failed);
  EXPECT_EQ(rep.failure_class, db::FailureClass::timeout);
  const db::JobDetail d = detail(job.id);
  EXPECT_EQ(d.job.state, db::JobState::failed);  // attempts remain, but a timeout is not retried
  EXPECT_EQ(d.job.failure_class, "timeout");
  EXPECT_NE(d.job.last_error->find("wall-time limit 100 s"), std::string::npos) << *d.job.last_error;
  EXPECT_FALSE(d.run.has_value());
}

TEST_F(Fixture, WorkerDefaultTimeLimitAppliesWhenTheSweepHasNone) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  auto run = [&](const solver::Scene& scene, const solver::RunHooks& hooks) {
    solver::RunResult r = result_for(scene);
    clock.advance(11.0);
    r.stop_reason = hooks.on_progress({}) ? solver::StopReason::completed : solver::StopReason::stopped_by_hook;
    return r;
  };
  WorkerOptions o = options();
  o.default_time_limit_s = 10.0;
  Worker w(c, clock, run, o);
  EXPECT_EQ(w.process_job(job).failure_class, db::FailureClass::timeout);
}

TEST_F(Fixture, UnstableRunFailsWithCauseTimeAndParticle) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  auto run = [&](const solver::Scene& scene, const solver::RunHooks&) {
    solver::RunResult r = result_for(scene);
    r.stop_reason = solver::StopReason::unstable;
    r.instability = solver::Instability{0.125, 17, "overlap 0.31 of radius > 0.25"};
    return r;
  };
  Worker w(c, clock, run, options());
  const JobReport rep = w.process_job(job);
  EXPECT_EQ(rep.failure_class, db::FailureClass::unstable);
  const db::JobDetail d = detail(job.id);
  EXPECT_EQ(d.job.state, db::JobState::failed);
  EXPECT_EQ(*d.job.last_error, "overlap 0.31 of radius > 0.25 at t_s=0.125, particle 17");
  EXPECT_EQ(*d.attempts[0].failure_class, "unstable");
}

TEST_F(Fixture, LostLeaseStopsTheRunAndWritesNothing) {
  add_sweep(1);
  const db::ClaimedJob job = claim("w1");
  std::optional<db::ClaimedJob> taken;
  bool hook_said_stop = false;
  auto run = [&](const solver::Scene& scene, const solver::RunHooks& hooks) {
    clock.advance(kLease_s + 1.0);  // w1 stalled past its lease; w2 reaps and re-claims
    taken = db::claim_next(c, db::testing::worker("w2"), kLease_s, clock.now_s());
    hook_said_stop = !hooks.on_progress({});
    solver::RunResult r = result_for(scene);
    r.stop_reason = solver::StopReason::stopped_by_hook;
    return r;
  };
  Worker w(c, clock, run, options("w1"));
  const JobReport rep = w.process_job(job);
  EXPECT_TRUE(hook_said_stop);
  EXPECT_EQ(rep.outcome, JobOutcome::lease_lost);
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->attempt, 2);
  const db::JobDetail d = detail(job.id);
  EXPECT_EQ(d.job.state, db::JobState::running);
  EXPECT_EQ(*d.job.leased_by, "w2");
  ASSERT_EQ(d.attempts.size(), 2u);
  EXPECT_EQ(*d.attempts[0].failure_class, "lease_expired");
  EXPECT_FALSE(d.run.has_value());
}

TEST_F(Fixture, StaleCompletionAfterReclaimIsRejected) {
  add_sweep(1);
  const db::ClaimedJob job = claim("w1");
  auto run = [&](const solver::Scene& scene, const solver::RunHooks&) {
    clock.advance(kLease_s + 1.0);  // a run that never calls its hook outlives its lease
    db::claim_next(c, db::testing::worker("w2"), kLease_s, clock.now_s());
    return result_for(scene);
  };
  Worker w(c, clock, run, options("w1"));
  EXPECT_EQ(w.process_job(job).outcome, JobOutcome::lease_lost);
  EXPECT_FALSE(detail(job.id).run.has_value());
}

TEST_F(Fixture, CancelledJobStopsAtTheNextHeartbeat) {
  const db::SweepId sweep = add_sweep(1);
  const db::ClaimedJob job = claim();
  bool hook_said_stop = false;
  auto run = [&](const solver::Scene& scene, const solver::RunHooks& hooks) {
    db::cancel(c, {sweep, {}}, clock.now_s());
    clock.advance(kLease_s / 2.0);
    hook_said_stop = !hooks.on_progress({});
    solver::RunResult r = result_for(scene);
    r.stop_reason = solver::StopReason::stopped_by_hook;
    return r;
  };
  Worker w(c, clock, run, options());
  EXPECT_EQ(w.process_job(job).outcome, JobOutcome::lease_lost);
  EXPECT_TRUE(hook_said_stop);
  EXPECT_EQ(detail(job.id).job.state, db::JobState::cancelled);
}

TEST_F(Fixture, ExceptionBecomesErrorAndIsRetriedAfterTheDelay) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  auto run = [](const solver::Scene&, const solver::RunHooks&) -> solver::RunResult {
    throw std::runtime_error("boom");
  };
  Worker w(c, clock, run, options());
  const JobReport rep = w.process_job(job);
  EXPECT_EQ(rep.outcome, JobOutcome::requeued);
  EXPECT_EQ(rep.failure_class, db::FailureClass::error);
  const db::JobDetail d = detail(job.id);
  EXPECT_EQ(d.job.state, db::JobState::queued);
  EXPECT_DOUBLE_EQ(d.job.run_after, clock.now_s() + 7.0);
  EXPECT_EQ(*d.attempts[0].message, "run failed: boom");
  EXPECT_FALSE(db::claim_next(c, db::testing::worker("w2"), kLease_s, clock.now_s()).has_value());
  clock.advance(7.0);
  EXPECT_TRUE(db::claim_next(c, db::testing::worker("w2"), kLease_s, clock.now_s()).has_value());
}

TEST_F(Fixture, BadAllocBecomesOutOfMemory) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  auto run = [](const solver::Scene&, const solver::RunHooks&) -> solver::RunResult { throw std::bad_alloc(); };
  Worker w(c, clock, run, options());
  EXPECT_EQ(w.process_job(job).failure_class, db::FailureClass::out_of_memory);
  EXPECT_EQ(*detail(job.id).attempts[0].failure_class, "out_of_memory");
}

TEST_F(Fixture, InconsistentResultBecomesErrorNotACrash) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  auto run = [](const solver::Scene&, const solver::RunHooks&) { return solver::RunResult{}; };  // no classes
  Worker w(c, clock, run, options());
  const JobReport rep = w.process_job(job);
  EXPECT_EQ(rep.failure_class, db::FailureClass::error);
  EXPECT_NE(rep.message.find("storing the result failed"), std::string::npos) << rep.message;
}

TEST_F(Fixture, InvalidSceneIsNotRetried) {
  add_sweep(1, std::nullopt, R"({"name":"x"})");
  const db::ClaimedJob job = claim();
  bool ran = false;
  auto run = [&](const solver::Scene& s, const solver::RunHooks&) {
    ran = true;
    return result_for(s);
  };
  Worker w(c, clock, run, options());
  const JobReport rep = w.process_job(job);
  EXPECT_FALSE(ran);
  EXPECT_EQ(rep.failure_class, db::FailureClass::invalid_scene);
  const db::JobDetail d = detail(job.id);
  EXPECT_EQ(d.job.state, db::JobState::failed);
  EXPECT_NE(d.job.last_error->find("/particles"), std::string::npos) << *d.job.last_error;
}

TEST_F(Fixture, SceneErrorFromTheSolverIsInvalidScene) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  auto run = [](const solver::Scene&, const solver::RunHooks&) -> solver::RunResult {
    throw solver::SceneError(std::vector<solver::Problem>{{"/run/time_step", "too large"}});
  };
  Worker w(c, clock, run, options());
  const JobReport rep = w.process_job(job);
  EXPECT_EQ(rep.failure_class, db::FailureClass::invalid_scene);
  EXPECT_NE(rep.message.find("/run/time_step: too large"), std::string::npos) << rep.message;
}

TEST_F(Fixture, StopRequestReleasesTheJobWithItsBudget) {
  add_sweep(1);
  const db::ClaimedJob job = claim();
  auto run = [&](const solver::Scene& scene, const solver::RunHooks& hooks) {
    stop = true;
    solver::RunResult r = result_for(scene);
    r.stop_reason = hooks.on_progress({}) ? solver::StopReason::completed : solver::StopReason::stopped_by_hook;
    return r;
  };
  Worker w(c, clock, run, options(), &stop);
  EXPECT_EQ(w.process_job(job).outcome, JobOutcome::released);
  const db::JobDetail d = detail(job.id);
  EXPECT_EQ(d.job.state, db::JobState::queued);
  EXPECT_EQ(d.job.max_attempts, 4);  // 3 + the released attempt given back
  EXPECT_EQ(d.attempts[0].outcome, db::AttemptOutcome::released);
}

TEST_F(Fixture, LoopDrainsTheQueueAndRespectsMaxJobs) {
  add_sweep(5);
  int calls = 0;
  auto run = [&](const solver::Scene& s, const solver::RunHooks&) {
    ++calls;
    return result_for(s);
  };
  WorkerOptions o = options();
  o.max_jobs = 2;
  Worker limited(c, clock, run, o);
  EXPECT_EQ(limited.run_loop().done, 2);
  Worker rest(c, clock, run, options("w2"));
  const WorkerSummary sum = rest.run_loop();
  EXPECT_EQ(sum.claimed, 3);
  EXPECT_EQ(sum.done, 3);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(db::counts_by_state(c).done, 5);
}

// A worker killed between storing the run and writing its fits (the run is done with 0 fits):
// simulated by a worker that stores runs without fitting them. The run stays fits_pending, its
// fitting leased to that worker until its job lease ends; then the next worker fits it.
TEST_F(Fixture, RunLeftWithoutFitsByAKilledWorkerIsFittedByTheNextOne) {
  add_sweep(1);
  auto run = [](const solver::Scene& s, const solver::RunHooks&) { return result_for(s); };
  WorkerOptions killed = options("killed-while-fitting");
  killed.fit_after_run = false;
  EXPECT_EQ(Worker(c, clock, run, killed).run_loop().done, 1);
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(*) FROM fits"), 0);
  EXPECT_EQ(db::count_fits_pending(c), 1);

  // The next worker waits for the fit lease of the killed one (like for a running job's lease),
  // then fits the run.
  const double t0 = clock.now_s();
  int sleeps = 0;
  Worker next(c, clock, run, options("w2"), nullptr, [&](double s) {
    ++sleeps;
    clock.advance(s + 1.0);
  });
  const WorkerSummary sum = next.run_loop();
  EXPECT_GE(sleeps, 1);
  EXPECT_GE(clock.now_s() - t0, kLease_s);  // not before the lease ended
  EXPECT_EQ(sum.pending_fits_done, 1);
  EXPECT_EQ(sum.claimed, 0);
  EXPECT_EQ(db::count_fits_pending(c), 0);
  // The sweep's two models (make_sweep: first_order, weibull), each a row of its own.
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(DISTINCT model) FROM fits"), 2);
  EXPECT_EQ(next.run_loop().pending_fits_done, 0);  // nothing left
}

TEST_F(Fixture, FittedRunIsNotPending) {
  add_sweep(2);
  auto run = [](const solver::Scene& s, const solver::RunHooks&) { return result_for(s); };
  Worker w(c, clock, run, options());
  const WorkerSummary sum = w.run_loop();
  EXPECT_EQ(sum.done, 2);
  EXPECT_EQ(sum.pending_fits_done, 0);
  EXPECT_EQ(db::count_fits_pending(c), 0);
  EXPECT_EQ(db::testing::scalar(c, "SELECT count(*) FROM runs WHERE fit_leased_by IS NOT NULL"), 0);
}

TEST_F(Fixture, LoopWaitsForAForeignLeaseToExpireAndReclaimsTheJob) {
  add_sweep(1);
  claim("dead-worker");  // never heartbeats again
  auto run = [](const solver::Scene& s, const solver::RunHooks&) { return result_for(s); };
  int sleeps = 0;
  Worker w(c, clock, run, options("w2"), nullptr, [&](double s) {
    ++sleeps;
    clock.advance(s + 1.0);
  });
  const WorkerSummary sum = w.run_loop();
  EXPECT_EQ(sum.done, 1);
  EXPECT_GE(sleeps, 1);
  const auto d = detail(db::JobId{1});
  ASSERT_EQ(d.attempts.size(), 2u);
  EXPECT_EQ(d.attempts[0].worker_id, "dead-worker");
  EXPECT_EQ(*d.attempts[0].failure_class, "lease_expired");
  EXPECT_EQ(d.attempts[1].outcome, db::AttemptOutcome::done);
}

TEST_F(Fixture, AutoResolutionIsChosenOnceRecordedAndReusedForTheSameFamily) {
  nlohmann::json doc = example_scene_json();
  doc["run"]["resolution"] = {{"mode", "auto"}, {"tolerance_max_abs_delta_r", 0.02}, {"pilot_seeds", 2}};
  add_sweep(2, std::nullopt, canonical_dump(canonical_scene(doc)));
  std::vector<double> fractions;
  auto run = [&](const solver::Scene& scene, const solver::RunHooks&) {
    EXPECT_FALSE(scene.run.resolution.has_value());
    fractions.push_back(std::get<solver::ContactTimeFraction>(scene.run.time_step).fraction);
    return result_for(scene);  // the same curves at every setting: |dR| = 0, every knob step is accepted
  };
  Worker w(c, clock, run, options());
  EXPECT_EQ(w.process_job(claim()).outcome, JobOutcome::done);
  // Pilot: 2 seeds x (reference 0.05, 0.1, 0.2 (0.4 > t_c/4 is never tried), softer contacts), then the run.
  ASSERT_EQ(fractions.size(), 9u);
  EXPECT_EQ(fractions.back(), 0.2);
  EXPECT_EQ(w.process_job(claim()).outcome, JobOutcome::done);
  ASSERT_EQ(fractions.size(), 10u);  // the second replicate reuses the choice: no new pilot
  EXPECT_EQ(fractions.back(), 0.2);

  db::Connection ro = tmp.open(db::OpenMode::read_only);
  const db::QueryResult q = db::query_read_only(ro, "SELECT diagnostics_json FROM runs ORDER BY id");
  ASSERT_EQ(q.rows.size(), 2u);
  const nlohmann::json first = nlohmann::json::parse(std::get<std::string>(q.rows[0][0]));
  const nlohmann::json second = nlohmann::json::parse(std::get<std::string>(q.rows[1][0]));
  EXPECT_EQ(first["resolution"]["source"], "pilot");
  EXPECT_EQ(first["resolution"]["pilot_runs"], 8);
  EXPECT_EQ(first["resolution"]["setting"]["/run/time_step/fraction_of_contact_time"], 0.2);
  EXPECT_EQ(first["resolution"]["setting"]["/material/particle_particle/normal_stiffness_n_per_m"], 2500.0);
  EXPECT_EQ(second["resolution"]["pilot_runs"], 0);
  EXPECT_NE(second["resolution"]["reason"].get<std::string>().find("reused"), std::string::npos);
  // The job detail (`sievebench show`) carries the same resolution record.
  const db::QueryResult jobs = db::query_read_only(ro, "SELECT job_id FROM runs ORDER BY id");
  const db::JobDetail d = detail(db::JobId{std::get<std::int64_t>(jobs.rows[0][0])});
  ASSERT_TRUE(d.run);
  EXPECT_EQ(nlohmann::json::parse(d.run->resolution_json), first["resolution"]);
}

}  // namespace
}  // namespace sievebench::jobs
