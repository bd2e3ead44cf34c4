#include "jobs/documents/convert.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sievebench/version.h"
#include "tests/support/class_summary.h"

namespace sievebench::jobs {
namespace {

using sievebench::testing::sphere_class;

solver::RunResult two_class_result() {
  solver::RunResult r;
  r.classes = {sphere_class("fines", 0.003, 3.5e-5, 100, 3.5e-3), sphere_class("coarse", 0.007, 4.5e-4, 10, 4.5e-3)};
  r.samples = {{0.0, {3.5e-3, 4.5e-3}, {100, 10}, 0.1, {}, {}}, {0.01, {1.75e-3, 4.5e-3}, {50, 10}, 0.05, {}, {}}};
  r.passages = {{7, 0, 0.004}, {9, 0, 0.006}};
  r.diagnostics.steps = 1234;
  r.diagnostics.settle_steps = 234;
  r.diagnostics.dt_s = 6.76e-6;
  r.diagnostics.min_contact_time_s = 1.3e-4;
  r.diagnostics.max_overlap_ratio = 0.012;
  r.diagnostics.wall_time_s = 2.5;
  r.diagnostics.cpu_time_s = 2.4;
  r.diagnostics.particle_steps = 110000;
  r.diagnostics.sphere_steps = 230000;
  r.diagnostics.particle_steps_per_s = 45833.3;
  r.diagnostics.pass_plane_z_m = -0.001;
  r.diagnostics.neighbor_rebuilds = 17;
  r.diagnostics.neighbor_skin_m = 3e-4;
  return r;
}

TEST(Convert, MapsEveryFieldAndProvenance) {
  const solver::RunResult res = two_class_result();
  const db::RunRecord r = to_run_record(res, {"abc123key", 42, "host:7", "dem"});
  EXPECT_EQ(r.solver_version, kVersion);
  EXPECT_EQ(r.git_hash, kGitHash);
  EXPECT_EQ(r.stop_reason, "completed");
  EXPECT_EQ(r.n_steps, 1234);
  EXPECT_EQ(r.settle_steps, 234);
  EXPECT_DOUBLE_EQ(r.dt_s, 6.76e-6);
  EXPECT_DOUBLE_EQ(r.min_contact_time_s, 1.3e-4);
  EXPECT_DOUBLE_EQ(r.max_overlap_ratio, 0.012);
  EXPECT_DOUBLE_EQ(r.wall_time_s, 2.5);
  EXPECT_DOUBLE_EQ(r.cpu_time_s, 2.4);
  EXPECT_EQ(r.particle_steps, 110000);
  EXPECT_DOUBLE_EQ(r.pass_plane_z_m, -0.001);
  EXPECT_EQ(r.neighbor_rebuilds, 17);
  EXPECT_DOUBLE_EQ(r.neighbor_skin_m, 3e-4);
  ASSERT_EQ(r.classes.size(), 2u);
  EXPECT_EQ(r.classes[1].name, "coarse");
  EXPECT_EQ(r.classes[1].initial_count, 10);
  ASSERT_EQ(r.samples.size(), 2u);
  EXPECT_EQ(r.samples[1].count, (std::vector<int>{50, 10}));
  EXPECT_DOUBLE_EQ(r.samples[1].mass_kg[0], 1.75e-3);
  EXPECT_DOUBLE_EQ(r.samples[0].kinetic_energy_j, 0.1);
  ASSERT_EQ(r.passages.size(), 2u);
  EXPECT_EQ(r.passages[1].particle_id, 9);
  EXPECT_FALSE(r.instability_cause.has_value());
  const auto diag = nlohmann::json::parse(r.diagnostics_json);
  EXPECT_EQ(diag.at("case_key"), "abc123key");
  EXPECT_EQ(diag.at("seed"), 42);
  EXPECT_EQ(diag.at("solver"), "dem");
  EXPECT_EQ(diag.at("worker_id"), "host:7");
  EXPECT_EQ(diag.at("sphere_steps"), 230000);  // the cost of clump-resolution studies (jobs/analysis/study.h)
}

TEST(Convert, InstabilityAndTestDoubleAreMarked) {
  solver::RunResult res = two_class_result();
  res.stop_reason = solver::StopReason::unstable;
  res.instability = solver::Instability{0.0123, 5, "speed 51 m/s > 12 m/s"};
  const db::RunRecord r = to_run_record(res, {"k", 1, "w", "fake"});
  EXPECT_EQ(r.stop_reason, "unstable");
  EXPECT_EQ(r.solver_version, std::string(kVersion) + "+fake");
  ASSERT_TRUE(r.instability_cause.has_value());
  EXPECT_EQ(*r.instability_cause, "speed 51 m/s > 12 m/s");
  EXPECT_EQ(r.instability_particle_id, 5);
  EXPECT_DOUBLE_EQ(*r.instability_t_s, 0.0123);
}

TEST(Convert, InconsistentResultIsRejected) {
  solver::RunResult res = two_class_result();
  res.samples[1].count.pop_back();
  EXPECT_THROW(to_run_record(res, {"k", 1, "w"}), std::invalid_argument);
  res = two_class_result();
  res.passages[0].size_class = 2;
  EXPECT_THROW(to_run_record(res, {"k", 1, "w"}), std::invalid_argument);
  res = two_class_result();
  res.classes.clear();
  res.samples.clear();
  res.passages.clear();
  EXPECT_THROW(to_run_record(res, {"k", 1, "w"}), std::invalid_argument);
}

TEST(Convert, StopReasonKeywordsMatchTheRunsTable) {
  EXPECT_EQ(stop_reason_keyword(solver::StopReason::completed), "completed");
  EXPECT_EQ(stop_reason_keyword(solver::StopReason::unstable), "unstable");
  EXPECT_EQ(stop_reason_keyword(solver::StopReason::stopped_by_hook), "stopped_by_hook");
}

}  // namespace
}  // namespace sievebench::jobs
