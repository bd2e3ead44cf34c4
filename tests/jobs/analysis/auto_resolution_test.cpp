#include "jobs/analysis/auto_resolution.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "jobs/documents/example_scene.h"
#include "jobs/io/problem.h"
#include "jobs/documents/scene_json.h"
#include "solver/material.h"

namespace sievebench::jobs {
namespace {

solver::Scene example() { return parse_scene(example_scene_json()); }

double fraction_of(const solver::Scene& s) { return std::get<solver::ContactTimeFraction>(s.run.time_step).fraction; }

solver::Scene with_auto(solver::Scene s, double tolerance) {
  solver::AutoResolution a;
  a.tolerance_max_abs_delta_r = tolerance;
  a.pilot_seeds = 2;
  s.run.resolution = a;
  return s;
}

// Synthetic "solver": every class keeps R(t) = exp(-k t) with k = 1 + kBias (f - f0) 1/s (f the
// time-step fraction, f0 = 0.05 the example's), plus a seed-dependent offset of +-kNoise / 2 at every
// t > 0; fractions above kUnstableFraction end unstable. Cost: particle-steps = 1e6 / f.
constexpr double kBias = 1.0, kNoise = 0.002, kUnstableFraction = 0.15;
solver::RunResult synthetic(const solver::Scene& s, const solver::RunHooks&) {
  solver::RunResult r;
  const double f = fraction_of(s);
  const double k = 1.0 + kBias * (f - 0.05);
  for (const auto& c : s.particles.classes) {
    solver::ClassSummary cs;
    cs.name = c.name;
    cs.initial_mass_kg = 1.0;
    r.classes.push_back(cs);
  }
  const double offset = (s.run.seed % 2 == 0 ? 0.5 : -0.5) * kNoise;
  for (int i = 0; i <= 50; ++i) {
    solver::ResidualSample smp;
    smp.t_s = 0.01 * i;
    for (size_t c = 0; c < r.classes.size(); ++c) smp.mass_kg.push_back(std::exp(-k * smp.t_s) + (i > 0 ? offset : 0));
    r.samples.push_back(smp);
  }
  r.diagnostics.particle_steps = static_cast<std::int64_t>(1e6 / f);
  r.diagnostics.cpu_time_s = 1.0 / f;
  r.diagnostics.dt_s = f * 1e-4;
  r.diagnostics.min_contact_time_s = 1e-4;
  r.stop_reason = solver::StopReason::completed;
  if (f > kUnstableFraction) {
    r.stop_reason = solver::StopReason::unstable;
    r.instability = solver::Instability{0.1, 1, "speed above the limit"};
  }
  return r;
}

TEST(AutoResolution, ApplySettingChangesOnlyTheNamedValues) {
  const solver::Scene s = example();
  const solver::Scene t = apply_setting(s, {{"/run/time_step/fraction_of_contact_time", "0.1"},
                                            {"/material/particle_particle/normal_stiffness_n_per_m", "2500"}});
  EXPECT_EQ(fraction_of(t), 0.1);
  EXPECT_EQ(*std::get<solver::LinearSpringParams>(t.material.particle_particle.law).normal_stiffness_n_per_m, 2500.0);
  EXPECT_EQ(*std::get<solver::LinearSpringParams>(t.material.particle_wall.law).normal_stiffness_n_per_m, *std::get<solver::LinearSpringParams>(s.material.particle_wall.law).normal_stiffness_n_per_m);
  EXPECT_EQ(t.run.seed, s.run.seed);
}

TEST(AutoResolution, ApplySettingNamesAMissingPointer) {
  try {
    apply_setting(example(), {{"/run/no_such_group/x", "1"}});
    FAIL() << "expected ProblemsError";
  } catch (const ProblemsError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].pointer, "/run/no_such_group/x");
  }
}

TEST(AutoResolution, CandidatesCoarsenEachKnobAndRespectTheStepCap) {
  const solver::Scene s = example();
  const std::vector<AxisValue> ref = {{"/run/time_step/fraction_of_contact_time", "0.1"},
                                      {"/material/particle_particle/normal_stiffness_n_per_m", "10000"},
                                      {"/material/particle_wall/normal_stiffness_n_per_m", "8000"}};
  // dt: x2 = 0.2 is allowed, x4 = 0.4 exceeds t_c / 4.
  const auto dt = pilot_candidates(s, ref, 0, 1e-4);
  ASSERT_EQ(dt.size(), 1u);
  EXPECT_EQ(dt[0][0].second, "0.2");
  // stiffness: both kinds / 4 in one candidate (the contact time doubles).
  const auto k = pilot_candidates(s, ref, 1, 1e-4);
  ASSERT_EQ(k.size(), 1u);
  EXPECT_EQ(k[0][1].second, "2500");
  EXPECT_EQ(k[0][2].second, "2000");
  // no clump class with a resolution in the example.
  EXPECT_TRUE(pilot_candidates(s, ref, 2, 1e-4).empty());
  const auto clump = pilot_candidates(s, {{"/particles/classes/0/shape/sphere_count", "6"}}, 2, 1e-4);
  ASSERT_EQ(clump.size(), 1u);
  EXPECT_EQ(clump[0][0].second, "4");  // ceil(2/3 * 6)
  EXPECT_TRUE(pilot_candidates(s, {{"/particles/classes/0/shape/sphere_count", "2"}}, 2, 1e-4).empty());
}

TEST(AutoResolution, PilotPicksTheCheapestStableSettingWithinTolerance) {
  // Reference f = 0.05; candidates f = 0.1 (|dR| <= max_t |exp(-t) - exp(-1.05 t)| = 0.05 * t e^-t
  // <= 0.05/e = 0.0184 at t = 1 s, here t <= 0.5 s: 0.05 * 0.5 * e^-0.5 = 0.0152) and f = 0.2
  // (unstable). The stiffness candidate leaves f unchanged in the synthetic model (|dR| = 0, the same
  // cost), so it is accepted; the choice must be f = 0.1.
  const solver::Scene s = with_auto(example(), 0.02);
  const ResolutionChoice ch = choose_by_pilot(s, synthetic, {});
  EXPECT_EQ(fraction_of(ch.scene), 0.1);
  EXPECT_FALSE(ch.scene.run.resolution.has_value());
  // expected |dR| of f = 0.1 against f = 0.05: 0.05 * t e^{-t} at t = 0.5 (the last sample) up to the
  // second-order term of exp: within 5 % of 0.01516.
  EXPECT_NEAR(ch.expected_max_abs_delta_r, 0.05 * 0.5 * std::exp(-0.5), 0.05 * 0.01516);
  // 2 seeds x (reference, f = 0.1, f = 0.2 unstable, stiffness) = 8 pilot runs.
  EXPECT_EQ(ch.pilot_runs, 8);
  ASSERT_GE(ch.tried.size(), 3u);
  EXPECT_EQ(ch.tried[0].verdict, Verdict::reference);
  EXPECT_EQ(ch.tried[2].verdict, Verdict::unstable);
  EXPECT_EQ(ch.to_json()["source"], "pilot");
}

TEST(AutoResolution, PilotKeepsTheSceneWhenNothingCheaperIsWithinTolerance) {
  // f = 0.1 deviates by 0.0152 > 0.01: rejected at the first candidate; stiffness (|dR| = 0) accepted.
  const solver::Scene s = with_auto(example(), 0.01);
  const ResolutionChoice ch = choose_by_pilot(s, synthetic, {});
  EXPECT_EQ(fraction_of(ch.scene), 0.05);
  EXPECT_NE(ch.reason.find("chose"), std::string::npos);
}

TEST(AutoResolution, StudyChoiceTakesTheCheapestOkSetting) {
  Study st;
  st.sweep_name = "dt-study";
  st.reference_index = 0;
  auto add = [&](const std::string& f, double cpu, double dr, Verdict v) {
    SettingSummary x;
    x.setting = {{"/run/time_step/fraction_of_contact_time", f}};
    x.median_cpu_s = cpu;
    x.max_abs_delta_r = dr;
    x.verdict = v;
    st.settings.push_back(x);
  };
  add("0.02", 10, 0, Verdict::reference);
  add("0.05", 4, 0.01, Verdict::ok);
  add("0.1", 2, 0.015, Verdict::ok);
  add("0.2", 1, 0.3, Verdict::wrong);
  const ResolutionChoice ch = choose_from_study(with_auto(example(), 0.02), st);
  EXPECT_EQ(fraction_of(ch.scene), 0.1);
  EXPECT_EQ(ch.source, "study dt-study");
  EXPECT_EQ(ch.expected_max_abs_delta_r, 0.015);
}

TEST(AutoResolution, FamilyKeyIgnoresTheSeedOnly) {
  solver::Scene a = with_auto(example(), 0.02), b = a, c = a;
  b.run.seed = a.run.seed + 7;
  c.run.simulated_time_s *= 2;
  EXPECT_EQ(resolution_family_key(a), resolution_family_key(b));
  EXPECT_NE(resolution_family_key(a), resolution_family_key(c));
}

TEST(AutoResolution, SolverRefusesAnUnresolvedScene) {
  EXPECT_THROW(solver::run(with_auto(example(), 0.02), {}), solver::SceneError);
}

TEST(AutoResolution, SceneJsonRoundTripsTheRequest) {
  nlohmann::json doc = example_scene_json();
  doc["run"]["resolution"] = "auto";
  solver::Scene s = parse_scene(doc);
  ASSERT_TRUE(s.run.resolution.has_value());
  EXPECT_EQ(s.run.resolution->tolerance_max_abs_delta_r, 0.02);
  doc["run"]["resolution"] = {{"mode", "auto"}, {"tolerance_max_abs_delta_r", 0.05}, {"pilot_seeds", 4}};
  s = parse_scene(doc);
  EXPECT_EQ(s.run.resolution->pilot_seeds, 4);
  EXPECT_EQ(parse_scene(scene_to_json(s)).run.resolution->tolerance_max_abs_delta_r, 0.05);
  doc["run"]["resolution"] = "fixed";
  EXPECT_FALSE(parse_scene(doc).run.resolution.has_value());
  EXPECT_FALSE(scene_to_json(parse_scene(doc))["run"].contains("resolution"));
  doc["run"]["resolution"] = "sometimes";
  try {
    parse_scene(doc);
    FAIL() << "expected ProblemsError";
  } catch (const ProblemsError& e) {
    EXPECT_EQ(e.problems().at(0).pointer, "/run/resolution");
  }
  doc["run"]["resolution"] = {{"mode", "auto"}, {"pilot_seeds", 0}};
  try {
    parse_scene(doc);
    FAIL() << "expected ProblemsError";
  } catch (const ProblemsError& e) {
    EXPECT_EQ(e.problems().at(0).pointer, "/run/resolution/pilot_seeds");
  }
}

}  // namespace
}  // namespace sievebench::jobs
