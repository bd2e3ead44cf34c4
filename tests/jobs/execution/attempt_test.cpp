// run_attempt on its own, with a FakeClock and the fake solver: every outcome and its failure class,
// message and retry flag, which every backend then records unchanged.
#include "jobs/execution/attempt.h"

#include <gtest/gtest.h>

#include <new>

#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"
#include "jobs/execution/fake_run.h"
#include "jobs/io/canonical.h"

namespace sievebench::jobs {
namespace {

std::string scene_text(const std::string& name, double simulated_time_s = 0.2) {
  nlohmann::json s = example_scene_json();
  s["name"] = name;
  s["run"]["simulated_time_s"] = simulated_time_s;
  return canonical_dump(canonical_scene(s));
}

struct AttemptTest : ::testing::Test {
  FakeClock clock{1.0e9};
  AttemptContext context(RunFunction run = fake_run) {
    AttemptContext c;
    c.run = std::move(run);
    c.clock = &clock;
    return c;
  }
  // The failure of an outcome (a copy: the outcome is a temporary); a default one if it is none.
  static AttemptFailure failure(const AttemptOutcome& o) {
    EXPECT_TRUE(std::holds_alternative<AttemptFailure>(o));
    return std::holds_alternative<AttemptFailure>(o) ? std::get<AttemptFailure>(o) : AttemptFailure{};
  }
};

TEST_F(AttemptTest, CompletedRunIsReturnedWithoutResolution) {
  const AttemptOutcome o = run_attempt(scene_text("ok"), context());
  ASSERT_TRUE(std::holds_alternative<AttemptRun>(o));
  const AttemptRun& r = std::get<AttemptRun>(o);
  EXPECT_EQ(r.result.stop_reason, solver::StopReason::completed);
  EXPECT_FALSE(r.result.samples.empty());
  EXPECT_FALSE(r.resolution.has_value());
}

TEST_F(AttemptTest, EveryFailureHasItsClassMessageAndRetryFlag) {
  {
    const AttemptFailure f = failure(run_attempt("{\"name\": 1}", context()));
    EXPECT_EQ(f.failure_class, db::FailureClass::invalid_scene);
    EXPECT_FALSE(f.retryable);
  }
  {
    const AttemptFailure f = failure(run_attempt(scene_text("x fake:unstable"), context()));
    EXPECT_EQ(f.failure_class, db::FailureClass::unstable);
    EXPECT_FALSE(f.retryable);
    EXPECT_FALSE(f.message.empty());
  }
  {
    const AttemptFailure f = failure(run_attempt(scene_text("x fake:throw"), context()));
    EXPECT_EQ(f.failure_class, db::FailureClass::error);
    EXPECT_EQ(f.message, "run failed: fake solver error");
    EXPECT_TRUE(f.retryable);
  }
  {
    const AttemptFailure f = failure(run_attempt(scene_text("x fake:bad_alloc"), context()));
    EXPECT_EQ(f.failure_class, db::FailureClass::out_of_memory);
    EXPECT_TRUE(f.retryable);
  }
}

TEST_F(AttemptTest, TimeLimitAndProbeTimeoutAreTimeoutsWithTheirCause) {
  auto slow = [this](const solver::Scene& s, const solver::RunHooks& h) {
    solver::RunHooks ticking = h;
    ticking.on_progress = [&](const solver::Progress& p) {
      clock.advance(1.0);  // one simulated wall second per progress call
      return h.on_progress(p);
    };
    return fake_run(s, ticking);
  };
  AttemptContext c = context(slow);
  c.time_limit_s = 2.5;
  const AttemptFailure limit = failure(run_attempt(scene_text("slow"), c));
  EXPECT_EQ(limit.failure_class, db::FailureClass::timeout);
  EXPECT_FALSE(limit.retryable);
  EXPECT_EQ(limit.message.rfind("wall-time limit 2.5 s exceeded after 3 s at ", 0), 0u) << limit.message;

  AttemptContext w = context();
  w.stop = [](const solver::Progress& p) -> std::optional<StopRequest> {
    if (p.fraction < 0.5) return std::nullopt;
    return StopRequest{StopRequest::Kind::timeout, "Slurm time-limit warning (SIGUSR1 from --signal)"};
  };
  const AttemptFailure warned = failure(run_attempt(scene_text("warned"), w));
  EXPECT_EQ(warned.failure_class, db::FailureClass::timeout);
  EXPECT_EQ(warned.message.rfind("Slurm time-limit warning (SIGUSR1 from --signal) after ", 0), 0u) << warned.message;
}

TEST_F(AttemptTest, ReleaseAndLeaseLossAreStopsNotFailures) {
  for (const StopRequest::Kind kind : {StopRequest::Kind::release, StopRequest::Kind::lease_lost}) {
    AttemptContext c = context();
    c.stop = [kind](const solver::Progress&) -> std::optional<StopRequest> { return StopRequest{kind, "stop"}; };
    const AttemptOutcome o = run_attempt(scene_text("stopped"), c);
    ASSERT_TRUE(std::holds_alternative<AttemptStopped>(o));
    EXPECT_EQ(std::get<AttemptStopped>(o).kind, kind);
  }
}

TEST_F(AttemptTest, AutoResolutionIsChosenOnceThenReusedForTheFamily) {
  nlohmann::json doc = example_scene_json();
  doc["run"]["simulated_time_s"] = 0.2;
  doc["run"]["resolution"] = {{"mode", "auto"}, {"tolerance_max_abs_delta_r", 0.02}, {"pilot_seeds", 2}};
  int runs = 0;
  auto counting = [&runs](const solver::Scene& s, const solver::RunHooks& h) {
    EXPECT_FALSE(s.run.resolution.has_value());
    ++runs;
    return fake_run(s, h);
  };
  ResolutionCache cache;
  AttemptContext c = context(counting);
  c.resolutions = &cache;
  const AttemptOutcome first = run_attempt(canonical_dump(canonical_scene(doc)), c);
  ASSERT_TRUE(std::holds_alternative<AttemptRun>(first));
  const ResolutionChoice& chosen = *std::get<AttemptRun>(first).resolution;
  EXPECT_EQ(chosen.source, "pilot");
  EXPECT_EQ(runs, chosen.pilot_runs + 1);  // the pilot's runs, then the run itself
  EXPECT_EQ(cache.size(), 1u);

  doc["run"]["seed"] = 2;  // another replicate of the same family
  const AttemptOutcome second = run_attempt(canonical_dump(canonical_scene(doc)), c);
  ASSERT_TRUE(std::holds_alternative<AttemptRun>(second));
  const ResolutionChoice& reused = *std::get<AttemptRun>(second).resolution;
  EXPECT_EQ(runs, chosen.pilot_runs + 2);  // no second pilot
  EXPECT_EQ(reused.pilot_runs, 0);
  EXPECT_EQ(reused.setting, chosen.setting);
  EXPECT_NE(reused.reason.find("reused"), std::string::npos);

  // The record that goes with the run into diagnostics_json.
  const db::RunRecord record = attempt_run_record(std::get<AttemptRun>(first).result,
                                                  RunProvenance{"k", 1, "w", "fake"}, chosen.to_json());
  EXPECT_EQ(nlohmann::json::parse(record.diagnostics_json)["resolution"], chosen.to_json());
}

TEST_F(AttemptTest, StoredStudyOutOfReachIsAFinalResolutionError) {
  nlohmann::json doc = example_scene_json();
  doc["run"]["resolution"] = {{"mode", "auto"}, {"study", "dt-study"}};
  const AttemptFailure f = failure(run_attempt(canonical_dump(canonical_scene(doc)), context()));
  EXPECT_EQ(f.failure_class, db::FailureClass::error);
  EXPECT_FALSE(f.retryable);
  EXPECT_EQ(f.message.rfind("resolution failed: ", 0), 0u) << f.message;
}

}  // namespace
}  // namespace sievebench::jobs
