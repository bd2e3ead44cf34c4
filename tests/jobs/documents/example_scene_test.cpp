#include "jobs/documents/example_scene.h"

#include <gtest/gtest.h>

#include <set>

#include "jobs/documents/scene_json.h"
#include "jobs/documents/sweep_spec.h"

namespace sievebench::jobs {
namespace {

TEST(ExampleScene, IsValidAndSmall) {
  const solver::Scene s = parse_scene(example_scene_json());
  int particles = 0;
  for (const auto& c : s.particles.classes) particles += c.count.value_or(0);
  // "runs in a few seconds on one core": a bed of 150-250 spheres on a 30 x 30 mm deck.
  EXPECT_GE(particles, 150);
  EXPECT_LE(particles, 250);
  EXPECT_EQ(s.deck.length_m, 0.03);
  EXPECT_EQ(s.deck.width_m, 0.03);
  EXPECT_LE(s.run.settle_time_s + s.run.simulated_time_s, 1.5);
}

TEST(ExampleScene, DemoSweepExpandsToTwelveDistinctJobs) {
  const SweepSpec spec = parse_sweep(demo_sweep_json(), {});
  const std::vector<JobSpec> jobs = expand(spec);
  ASSERT_EQ(jobs.size(), 12u);  // 3 frequencies x 2 amplitudes x 2 seeds
  std::set<std::string> keys;
  for (const JobSpec& j : jobs) keys.insert(j.case_key);
  EXPECT_EQ(keys.size(), jobs.size());
  EXPECT_EQ(spec.seeds, (std::vector<std::uint64_t>{1, 2}));
}

}  // namespace
}  // namespace sievebench::jobs
