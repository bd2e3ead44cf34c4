// Acceptance test of "resolution": "auto" with the real solver: the automatically chosen setting
// keeps the seed-mean residual curve within the tolerance of the conservative default (the scene as
// given) while doing fewer particle-steps. Checked OUT OF SAMPLE: the pilot uses seeds 1..3 over the
// first 0.4 s; the comparison uses seeds 101..104 over the full 1 s.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "jobs/analysis/auto_resolution.h"
#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"

namespace sievebench::jobs {
namespace {

// Tolerance on max |dR| of the seed means: the user's knob; 0.05 is above the 4-seed noise of this
// scene's means (~0.06 / sqrt(4) = 0.03) so that it can be met, and below the error of the softest
// candidates measured for it (dt = t_c/5 with k / 4: 0.056).
constexpr double kTolerance = 0.05;

// The example deck (30 x 30 mm, 5 mm square holes) with 300 fines of 3 mm and 20 oversize 7 mm
// spheres: many fines keep the seed-to-seed noise of the fines curve near 0.06 per seed (measured,
// max over t), so four seeds resolve differences of a few hundredths.
solver::Scene scene() {
  nlohmann::json doc = example_scene_json();
  doc["particles"]["classes"] = {{{"name", "fines"}, {"diameter_m", 0.003}, {"count", 300}},
                                 {{"name", "over"}, {"diameter_m", 0.007}, {"count", 20}}};
  doc["particles"]["packing"]["z_max_m"] = 0.04;
  doc["deck"]["side_wall_height_m"] = 0.045;
  doc["run"]["simulated_time_s"] = 1.0;
  doc["run"]["resolution"] = {{"mode", "auto"}, {"tolerance_max_abs_delta_r", kTolerance},
                              {"pilot_seeds", 3}, {"pilot_time_s", 0.4}};
  return parse_scene(doc);
}

std::vector<double> mean_fines_curve(const solver::Scene& s, std::int64_t& particle_steps) {
  std::vector<double> mean;
  for (std::uint64_t seed = 101; seed <= 104; ++seed) {
    solver::Scene si = s;
    si.run.seed = seed;
    const solver::RunResult r = solver::run(si, {});
    EXPECT_EQ(r.stop_reason, solver::StopReason::completed);
    particle_steps += r.diagnostics.particle_steps;
    if (mean.empty()) mean.assign(r.samples.size(), 0.0);
    EXPECT_EQ(mean.size(), r.samples.size());
    for (size_t i = 0; i < std::min(mean.size(), r.samples.size()); ++i)
      mean[i] += r.samples[i].mass_kg[0] / r.classes[0].initial_mass_kg / 4.0;
  }
  return mean;
}

TEST(AutoResolutionAcceptance, StaysWithinToleranceAtLowerCost) {
  const solver::Scene s = scene();
  const ResolutionChoice ch = resolve_auto(s, "", solver::run, {});
  std::printf("%s", ch.text().c_str());
  ASSERT_FALSE(ch.setting.empty()) << "the pilot kept the conservative setting: " << ch.reason;

  solver::Scene conservative = s;
  conservative.run.resolution.reset();
  std::int64_t steps_default = 0, steps_auto = 0;
  const std::vector<double> ref = mean_fines_curve(conservative, steps_default);
  const std::vector<double> got = mean_fines_curve(ch.scene, steps_auto);
  ASSERT_EQ(ref.size(), got.size());
  double max_dr = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) max_dr = std::max(max_dr, std::abs(ref[i] - got[i]));
  std::printf("out of sample (seeds 101-104, 1 s): max |dR| %.4f, particle-steps %lld (auto) vs %lld (default)\n",
              max_dr, static_cast<long long>(steps_auto), static_cast<long long>(steps_default));
  // Two-sided: within the user's tolerance, and not identical (a changed setting that reproduces the
  // conservative curve to < 1e-9 would mean the knob was not applied at all).
  EXPECT_LE(max_dr, kTolerance);
  EXPECT_GT(max_dr, 1e-9);
  // Cheaper: at least 1.5x fewer particle-steps (every accepted knob step halves dt or more).
  EXPECT_LT(1.5 * static_cast<double>(steps_auto), static_cast<double>(steps_default));
}

}  // namespace
}  // namespace sievebench::jobs
