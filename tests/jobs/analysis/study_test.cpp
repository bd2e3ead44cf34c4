#include "jobs/analysis/study.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "db/job_queue.h"
#include "db/sweep_store.h"
#include "tests/db/temp_db.h"

namespace sievebench::jobs {
namespace {

const std::string kAxis = "/run/time_step/fraction_of_contact_time";

// Samples f on t = 0, dt, ..., t_end (i * dt, as the solver's output times).
StudyCurve sampled(int size_class, double dt, double t_end, const std::function<double(double)>& f) {
  StudyCurve c;
  c.size_class = size_class;
  c.class_name = "c" + std::to_string(size_class);
  const int n = static_cast<int>(std::lround(t_end / dt));
  for (int i = 0; i <= n; ++i) {
    c.t_s.push_back(i * dt);
    c.remaining_fraction.push_back(f(i * dt));
  }
  return c;
}

StudyRunData done_run(const std::string& value, std::uint64_t seed, double cpu_s, double particle_steps,
                      std::vector<StudyCurve> curves) {
  StudyRunData r;
  r.job_id = static_cast<std::int64_t>(seed);
  r.seed = seed;
  r.setting = {{kAxis, value}};
  r.state = "done";
  r.cpu_time_s = cpu_s;
  r.wall_time_s = cpu_s;
  r.particle_steps = particle_steps;
  r.particle_steps_per_s = particle_steps / cpu_s;
  r.dt_s = 1e-5;
  r.curves = std::move(curves);
  return r;
}

StudyRunData failed_run(const std::string& value, const std::string& failure_class) {
  StudyRunData r;
  r.setting = {{kAxis, value}};
  r.state = "failed";
  r.failure_class = failure_class;
  r.failure_message = failure_class + " at t = 0.1 s";
  return r;
}

std::function<double(double)> expo(double k, double offset = 0.0) {
  return [k, offset](double t) { return std::exp(-k * t) + offset; };
}

Study analyse(const std::vector<StudyRunData>& runs, StudyOptions o = {}) {
  return analyse_study("s", 1, {kAxis}, runs, o);
}

const SettingSummary& setting(const Study& s, const std::string& value) {
  for (const SettingSummary& x : s.settings) {
    if (x.setting.at(0).second == value) return x;
  }
  throw std::runtime_error("no setting " + value);
}

TEST(JobsStudy, InterpolationIsExactAtSamplesAndLinearBetween) {
  const std::vector<double> t{0.0, 0.1, 0.3}, y{1.0, 0.8, 0.2};
  EXPECT_EQ(interpolate_linear(t, y, 0.1), 0.8);
  EXPECT_EQ(interpolate_linear(t, y, 0.0), 1.0);
  EXPECT_EQ(interpolate_linear(t, y, 0.3), 0.2);
  // Midpoint of (0.1, 0.8)-(0.3, 0.2): 0.5; a quarter into the first interval: 0.95. Rounding of
  // (x - t0)/(t1 - t0) is a few ulp.
  EXPECT_NEAR(interpolate_linear(t, y, 0.2), 0.5, 1e-14);
  EXPECT_NEAR(interpolate_linear(t, y, 0.025), 0.95, 1e-14);
}

TEST(JobsStudy, ConstantOffsetGivesExactMaxDeltaAndSeedMeanCancelsNoise) {
  // Reference: two seeds at exp(-t) ± 0.01, mean exactly exp(-t), each seed 0.01 from it.
  // Setting 0.2: one seed at exp(-t) + 0.03 -> max|dR| = 0.03 (only rounding of the sums, < 1e-15).
  // Setting 0.1: seeds ±0.04 around exp(-t) -> mean equal to the reference, max|dR| ~ 0.
  const std::vector<StudyRunData> runs{
      done_run("0.02", 1, 10.0, 1e6, {sampled(0, 0.05, 2.0, expo(1.0, +0.01))}),
      done_run("0.02", 2, 10.0, 1e6, {sampled(0, 0.05, 2.0, expo(1.0, -0.01))}),
      done_run("0.2", 1, 1.0, 1e5, {sampled(0, 0.05, 2.0, expo(1.0, 0.03))}),
      done_run("0.1", 1, 2.0, 2e5, {sampled(0, 0.05, 2.0, expo(1.0, +0.04))}),
      done_run("0.1", 2, 2.0, 2e5, {sampled(0, 0.05, 2.0, expo(1.0, -0.04))}),
  };
  const Study s = analyse(runs);
  ASSERT_EQ(s.settings.size(), 3u);
  EXPECT_EQ(s.reference_index, 0);
  EXPECT_NEAR(s.reference_noise, 0.01, 1e-12);
  EXPECT_EQ(setting(s, "0.02").verdict, Verdict::reference);
  EXPECT_EQ(setting(s, "0.02").max_abs_delta_r, 0.0);
  EXPECT_NEAR(setting(s, "0.2").max_abs_delta_r, 0.03, 1e-12);
  EXPECT_EQ(setting(s, "0.2").verdict, Verdict::wrong);  // 0.03 > default tolerance 0.02
  EXPECT_NEAR(setting(s, "0.1").max_abs_delta_r, 0.0, 1e-12);
  EXPECT_EQ(setting(s, "0.1").verdict, Verdict::ok);
  EXPECT_EQ(setting(s, "0.1").n_runs, 2);
  EXPECT_EQ(setting(s, "0.1").n_done, 2);
  EXPECT_EQ(setting(s, "0.02").median_cpu_s, 10.0);
}

TEST(JobsStudy, DifferentSampleTimesAreInterpolatedInsideTheOverlap) {
  // R = 1 - 0.4 t is linear, so linear interpolation between samples is exact: the setting (offset
  // 0.02, sampled every 0.15 s up to 1.5 s) differs from the reference (every 0.1 s up to 2 s) by
  // exactly 0.02 on the overlap [0, 1.5]. Beyond 1.5 s the setting has no data; its second seed
  // (every 0.07 s up to 1.4 s) narrows the overlap further but does not change the offset.
  const auto line = [](double off) { return [off](double t) { return 1.0 - 0.4 * t + off; }; };
  const std::vector<StudyRunData> runs{
      done_run("0.02", 1, 10.0, 1e6, {sampled(0, 0.1, 2.0, line(0.0))}),
      done_run("0.05", 1, 4.0, 4e5, {sampled(0, 0.15, 1.5, line(0.02))}),
      done_run("0.05", 2, 4.0, 4e5, {sampled(0, 0.07, 1.4, line(0.02))}),
  };
  StudyOptions o;
  o.tolerance_max_abs_delta_r = 0.025;
  const Study s = analyse(runs, o);
  EXPECT_NEAR(setting(s, "0.05").max_abs_delta_r, 0.02, 1e-12);
  EXPECT_EQ(setting(s, "0.05").verdict, Verdict::ok);
  EXPECT_EQ(s.reference_index, 0);
  EXPECT_TRUE(std::isnan(s.reference_noise));  // one reference seed
}

TEST(JobsStudy, MaxDeltaAndPassageTimeErrorsMatchAnalyticExponentials) {
  // Reference R = exp(-2 t), setting R = exp(-2.5 t), sampled every 1 ms.
  // t50 = ln 2 / k, t90 = ln 10 / k, so both relative errors are |2/2.5 - 1| = 0.2 exactly;
  // linear interpolation of a convex curve delays the crossing by at most k dt^2 / 8 = 3e-7 s, i.e.
  // ~1e-6 relative: tolerance 1e-5.
  // max_t (e^{-2t} - e^{-2.5t}) at e^{0.5 t} = 1.25: 1.25^-4 - 1.25^-5 = 0.08192; the sampled maximum
  // is within f'' dt^2 / 8 < 1e-6 of it.
  const std::vector<StudyRunData> runs{
      done_run("0.02", 1, 10.0, 1e6, {sampled(0, 0.001, 3.0, expo(2.0)), sampled(1, 0.001, 3.0, expo(0.0))}),
      done_run("0.05", 1, 4.0, 4e5, {sampled(0, 0.001, 3.0, expo(2.5)), sampled(1, 0.001, 3.0, expo(0.0))}),
  };
  const Study s = analyse(runs);
  const SettingSummary& b = setting(s, "0.05");
  EXPECT_NEAR(b.t50_rel_err, 0.2, 1e-5);
  EXPECT_NEAR(b.t90_rel_err, 0.2, 1e-5);
  EXPECT_NEAR(b.max_abs_delta_r, 0.08192, 1e-6);
  EXPECT_EQ(b.verdict, Verdict::wrong);
  // The reference against itself: 0; class 1 (R = 1, never passes) does not contribute.
  EXPECT_EQ(setting(s, "0.02").t50_rel_err, 0.0);
}

TEST(JobsStudy, PassageErrorsAreNaNWhenNoClassReachesTheLevel) {
  // R = 1 - 0.3 t on [0, 1]: reaches 0.7 only, never 0.5 or 0.1.
  const auto slow = [](double t) { return 1.0 - 0.3 * t; };
  const std::vector<StudyRunData> runs{
      done_run("0.02", 1, 10.0, 1e6, {sampled(0, 0.1, 1.0, slow)}),
      done_run("0.05", 1, 4.0, 4e5, {sampled(0, 0.1, 1.0, slow)}),
  };
  const Study s = analyse(runs);
  EXPECT_TRUE(std::isnan(setting(s, "0.05").t50_rel_err));
  EXPECT_TRUE(std::isnan(setting(s, "0.05").t90_rel_err));
  EXPECT_EQ(setting(s, "0.05").max_abs_delta_r, 0.0);
}

TEST(JobsStudy, AutoReferenceIsTheFinestStableSetting) {
  const auto c = [] { return std::vector<StudyCurve>{sampled(0, 0.1, 1.0, expo(1.0))}; };
  // 0.01 has the most particle-steps but one of its seeds blew up: not a reference. Among the rest
  // 0.02 and 0.03 tie at 1e6 (median of {1e6, 1e6} and {5e5, 1.5e6}): the earlier one wins.
  std::vector<StudyRunData> runs{
      done_run("0.01", 1, 20.0, 2e6, c()), failed_run("0.01", "unstable"),
      done_run("0.02", 1, 10.0, 1e6, c()), done_run("0.02", 2, 10.0, 1e6, c()),
      done_run("0.03", 1, 10.0, 5e5, c()), done_run("0.03", 2, 10.0, 1.5e6, c()),
      done_run("0.05", 1, 4.0, 4e5, c()),
  };
  Study s = analyse(runs);
  EXPECT_EQ(s.reference_index, 1);
  ASSERT_EQ(s.options.reference.size(), 1u);
  EXPECT_EQ(s.options.reference[0], (AxisValue{kAxis, "0.02"}));
  EXPECT_EQ(setting(s, "0.01").verdict, Verdict::unstable);
  EXPECT_EQ(setting(s, "0.03").median_particle_steps, 1e6);
  EXPECT_EQ(setting(s, "0.03").verdict, Verdict::ok);
}

// Clump resolution: the settings simulate the same particles (equal particle-steps) with different
// numbers of member spheres; the reference is the one with the most sphere-steps. When a setting's
// runs carry no sphere-steps (stored before they were recorded) the choice falls back to
// particle-steps for all (here the tie goes to the first setting).
TEST(JobsStudy, AutoReferenceCountsSphereStepsWhenEveryRunHasThem) {
  const auto c = [] { return std::vector<StudyCurve>{sampled(0, 0.1, 1.0, expo(1.0))}; };
  auto with_spheres = [&](const std::string& v, double spheres) {
    StudyRunData r = done_run(v, 1, 10.0, 1e6, c());
    r.sphere_steps = spheres;
    return r;
  };
  std::vector<StudyRunData> runs{with_spheres("2", 2e6), with_spheres("8", 8e6), with_spheres("4", 4e6)};
  Study s = analyse(runs);
  EXPECT_EQ(s.reference_index, 1);
  EXPECT_EQ(setting(s, "8").median_sphere_steps, 8e6);
  runs[2].sphere_steps = kStudyNaN;
  s = analyse(runs);
  EXPECT_EQ(s.reference_index, 0);
  EXPECT_TRUE(std::isnan(setting(s, "4").median_sphere_steps));
}

TEST(JobsStudy, ExplicitReferenceMatchesByPointerTokenAndNumericValue) {
  const auto c = [](double off) { return std::vector<StudyCurve>{sampled(0, 0.1, 1.0, expo(1.0, off))}; };
  const std::vector<StudyRunData> runs{done_run("0.02", 1, 10.0, 1e6, c(0.0)), done_run("0.05", 1, 4.0, 4e5, c(0.01))};
  StudyOptions o;
  o.reference = {{"fraction_of_contact_time", "5e-2"}};  // last token; 5e-2 == 0.05 as numbers
  const Study s = analyse(runs, o);
  EXPECT_EQ(s.reference_index, 1);
  EXPECT_EQ(setting(s, "0.05").verdict, Verdict::reference);
  EXPECT_NEAR(setting(s, "0.02").max_abs_delta_r, 0.01, 1e-12);

  o.reference = {{"/run/neighbor_skin_m", "0.001"}};
  EXPECT_THROW(analyse(runs, o), std::invalid_argument);
  o.reference = {{kAxis, "0.07"}};
  EXPECT_THROW(analyse(runs, o), std::invalid_argument);
  o.reference = {{kAxis, "0.3"}};
  std::vector<StudyRunData> with_failed = runs;
  with_failed.push_back(failed_run("0.3", "timeout"));
  EXPECT_THROW(analyse(with_failed, o), std::invalid_argument);  // no done run in that setting
}

TEST(JobsStudy, ReferenceInAGridMustSelectOneSetting) {
  const std::string skin = "/run/neighbor_skin_m";
  const auto run = [&](const std::string& dt, const std::string& sk, double off) {
    StudyRunData r = done_run(dt, 1, 1.0, 1e5, {sampled(0, 0.1, 1.0, expo(1.0, off))});
    r.setting.emplace_back(skin, sk);
    return r;
  };
  const std::vector<StudyRunData> runs{run("0.02", "0.0001", 0.0), run("0.02", "0.0005", 0.004),
                                       run("0.05", "0.0001", 0.01), run("0.05", "0.0005", 0.012)};
  StudyOptions o;
  o.reference = {{kAxis, "0.02"}};  // two settings have dt/t_c 0.02
  EXPECT_THROW(analyse_study("s", 1, {kAxis, skin}, runs, o), std::invalid_argument);
  o.reference = {{kAxis, "0.02"}, {"neighbor_skin_m", "0.0005"}};
  const Study s = analyse_study("s", 1, {kAxis, skin}, runs, o);
  EXPECT_EQ(s.reference_index, 1);
  EXPECT_NEAR(s.settings[0].max_abs_delta_r, 0.004, 1e-12);
  EXPECT_NEAR(s.settings[3].max_abs_delta_r, 0.008, 1e-12);
}

TEST(JobsStudy, StringAxisValueMatchesBareWord) {
  const std::string integrator = "/run/integrator";
  const auto run = [&](const std::string& v, double off, std::uint64_t seed) {
    StudyRunData r = done_run("0.02", seed, 1.0, 1e5, {sampled(0, 0.1, 1.0, expo(1.0, off))});
    r.setting = {{integrator, v}};
    return r;
  };
  StudyOptions o;
  o.reference = {{integrator, "gear5"}};
  const Study s = analyse_study("s", 1, {integrator}, {run("\"verlet\"", 0.005, 1), run("\"gear5\"", 0.0, 2)}, o);
  EXPECT_EQ(s.reference_index, 1);
  EXPECT_NEAR(s.settings[0].max_abs_delta_r, 0.005, 1e-12);
}

TEST(JobsStudy, VerdictRules) {
  const auto c = [](double off) { return std::vector<StudyCurve>{sampled(0, 0.1, 1.0, expo(1.0, off))}; };
  StudyRunData queued;
  queued.setting = {{kAxis, "0.6"}};
  queued.state = "queued";
  StudyRunData no_curves = done_run("0.7", 1, 1.0, 1e4, {});
  const std::vector<StudyRunData> runs{
      done_run("0.02", 1, 10.0, 1e6, c(0.0)),
      // one unstable of three runs, two done and accurate: still unstable
      done_run("0.1", 1, 2.0, 2e5, c(0.0)), done_run("0.1", 2, 2.0, 2e5, c(0.0)), failed_run("0.1", "unstable"),
      failed_run("0.2", "unstable"), failed_run("0.2", "unstable"),
      failed_run("0.3", "timeout"),                                          // failed for another reason
      done_run("0.4", 1, 1.5, 1.5e5, c(0.0)), failed_run("0.4", "crash"),  // a done run decides
      done_run("0.5", 1, 1.2, 1.2e5, c(0.0201)),                            // just above tolerance
      queued, no_curves,
  };
  const Study s = analyse(runs);
  EXPECT_EQ(setting(s, "0.02").verdict, Verdict::reference);
  EXPECT_EQ(setting(s, "0.1").verdict, Verdict::unstable);
  EXPECT_EQ(setting(s, "0.1").n_unstable, 1);
  EXPECT_EQ(setting(s, "0.1").n_done, 2);
  EXPECT_EQ(setting(s, "0.2").verdict, Verdict::unstable);
  EXPECT_EQ(setting(s, "0.2").failure_message, "unstable at t = 0.1 s");
  EXPECT_EQ(setting(s, "0.3").verdict, Verdict::failed);
  EXPECT_EQ(setting(s, "0.3").n_failed, 1);
  EXPECT_EQ(setting(s, "0.4").verdict, Verdict::ok);
  EXPECT_EQ(setting(s, "0.4").n_failed, 1);
  EXPECT_EQ(setting(s, "0.5").verdict, Verdict::wrong);
  EXPECT_EQ(setting(s, "0.6").verdict, Verdict::no_data);
  EXPECT_EQ(setting(s, "0.7").verdict, Verdict::no_data);
  EXPECT_EQ(to_string(Verdict::unstable), "unstable");
  EXPECT_EQ(to_string(Verdict::no_data), "no_data");
  StudyOptions loose;
  loose.tolerance_max_abs_delta_r = 0.05;
  EXPECT_EQ(setting(analyse(runs, loose), "0.5").verdict, Verdict::ok);
}

TEST(JobsStudy, ParetoFrontOnHandMadeSet) {
  // (median cpu s, max|dR|): ref (10, 0), A (1, 0.05), B (2, 0.01), C (3, 0.02) dominated by B,
  // D (2, 0.05) dominated by A (cheaper, equal error), E (0.5, ...) unstable: never on the front.
  const auto c = [](double off) { return std::vector<StudyCurve>{sampled(0, 0.1, 1.0, expo(1.0, off))}; };
  std::vector<StudyRunData> runs{
      done_run("ref", 1, 10.0, 1e6, c(0.0)), done_run("A", 1, 1.0, 1e5, c(0.05)),
      done_run("B", 1, 2.0, 2e5, c(0.01)),   done_run("C", 1, 3.0, 3e5, c(0.02)),
      done_run("D", 1, 2.0, 2e5, c(0.05)),   done_run("E", 1, 0.5, 5e4, c(0.0)), failed_run("E", "unstable"),
  };
  const Study s = analyse(runs);
  ASSERT_EQ(s.reference_index, 0);
  EXPECT_TRUE(setting(s, "ref").pareto);
  EXPECT_TRUE(setting(s, "A").pareto);
  EXPECT_TRUE(setting(s, "B").pareto);
  EXPECT_FALSE(setting(s, "C").pareto);
  EXPECT_FALSE(setting(s, "D").pareto);
  EXPECT_FALSE(setting(s, "E").pareto);
}

TEST(JobsStudy, NoQualifyingReferenceLeavesErrorsUnset) {
  const Study s = analyse({failed_run("0.5", "unstable"), failed_run("1.0", "timeout")});
  EXPECT_EQ(s.reference_index, -1);
  EXPECT_EQ(setting(s, "0.5").verdict, Verdict::unstable);
  EXPECT_EQ(setting(s, "1.0").verdict, Verdict::failed);
  EXPECT_TRUE(std::isnan(setting(s, "0.5").max_abs_delta_r));
}

TEST(JobsStudy, LoadStudyReadsSettingsStatesAndCurvesFromTheDatabase) {
  db::testing::TempDb tdb;
  {
    db::Connection c = tdb.open_migrated();
    db::SweepSpec spec = db::testing::make_sweep("dt-study", 1);
    // A numerical-setting axis: a study over physical parameters alone is refused (see below).
    spec.spec_json =
        R"({"name":"dt-study","axes":[{"path":"/run/time_step/fraction_of_contact_time","values":[0.02,0.05]}]})";
    std::vector<db::NewJob> jobs = db::testing::make_jobs(2);
    jobs[0].axes_json = R"({"/run/time_step/fraction_of_contact_time":0.02})";
    jobs[1].axes_json = R"({"/run/time_step/fraction_of_contact_time":0.05})";
    db::insert_sweep(c, spec, jobs, 1.0);
    const auto j1 = db::claim_next(c, db::testing::worker("w"), 60.0, 2.0);
    db::RunRecord run = db::testing::make_run(5, 0);
    run.cpu_time_s = 3.0;
    run.particle_steps = 1000;
    run.diagnostics_json = R"({"sphere_steps":2500})";
    db::complete(c, j1->id, j1->attempt, "w", run, 3.0);
    const auto j2 = db::claim_next(c, db::testing::worker("w"), 60.0, 4.0);
    db::FailureReport f;
    f.failure_class = db::FailureClass::unstable;
    f.message = "overlap 0.3 of radius";
    db::fail(c, j2->id, j2->attempt, "w", f, 5.0);
  }
  const Study s = load_study(tdb.path(), "dt-study", {});
  EXPECT_EQ(s.sweep_name, "dt-study");
  EXPECT_EQ(s.axes, std::vector<std::string>{"/run/time_step/fraction_of_contact_time"});
  ASSERT_EQ(s.settings.size(), 2u);
  EXPECT_EQ(s.settings[0].setting, (std::vector<AxisValue>{{"/run/time_step/fraction_of_contact_time", "0.02"}}));
  EXPECT_EQ(s.settings[0].verdict, Verdict::reference);
  EXPECT_EQ(s.settings[0].median_cpu_s, 3.0);
  EXPECT_EQ(s.settings[0].median_particle_steps, 1000.0);
  EXPECT_EQ(s.settings[0].median_sphere_steps, 2500.0);  // from runs.diagnostics_json
  EXPECT_EQ(s.settings[0].dt_s, 1e-5);
  EXPECT_EQ(s.settings[1].verdict, Verdict::unstable);
  EXPECT_EQ(s.settings[1].failure_message, "overlap 0.3 of radius");
  // Same sweep by id; unknown sweep is an error naming it.
  EXPECT_EQ(load_study(tdb.path(), std::to_string(s.sweep_id), {}).sweep_name, "dt-study");
  try {
    load_study(tdb.path(), "nope", {});
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
  }
}

// The defect: on integrator x dt/t_c the setting with the most particle-steps (forward_euler at the
// smallest dt/t_c, whose runs lasted longest) was taken as the reference and every velocity-Verlet
// setting was `wrong`. The reference is now the most accurate scheme (velocity_verlet, orders (1, 2)
// against forward_euler's (1, 1)) at its finest time step, whatever the cost.
TEST(JobsStudy, AutoReferenceIsTheMostAccurateSchemeAtItsFinestStepNotTheCostliest) {
  const std::string integrator = "/run/integrator";
  const auto run = [&](const std::string& scheme, const std::string& fraction, double dt_s, double steps,
                       double offset) {
    StudyRunData r = done_run(fraction, 1, steps / 1e5, steps, {sampled(0, 0.1, 1.0, expo(1.0, offset))});
    r.setting = {{integrator, "\"" + scheme + "\""}, {kAxis, fraction}};
    r.dt_s = dt_s;
    r.sphere_steps = steps;
    return r;
  };
  const std::vector<StudyRunData> runs{
      run("forward_euler", "0.025", 2.5e-6, 4e6, 0.05),  // most particle-steps, least accurate
      run("forward_euler", "0.05", 5e-6, 2e6, 0.1),
      run("velocity_verlet", "0.025", 2.5e-6, 3e6, 0.0),
      run("velocity_verlet", "0.05", 5e-6, 1.5e6, 0.01),
  };
  const Study s = analyse_study("s", 1, {integrator, kAxis}, runs, {});
  EXPECT_EQ(s.reference_index, 2);
  EXPECT_TRUE(s.physical_axes.empty());
  EXPECT_EQ(s.settings[2].verdict, Verdict::reference);
  EXPECT_EQ(s.settings[3].verdict, Verdict::ok);  // |dR| = 0.01 <= 0.02
  EXPECT_EQ(s.settings[0].verdict, Verdict::wrong);
  EXPECT_NEAR(s.settings[0].max_abs_delta_r, 0.05, 1e-12);
}

// Finest time step wins over work done: a finer dt with fewer sphere-steps (fewer particles left)
// is still the reference.
TEST(JobsStudy, AutoReferenceIsTheFinestTimeStepEvenWithLessWork) {
  const auto c = [] { return std::vector<StudyCurve>{sampled(0, 0.1, 1.0, expo(1.0))}; };
  StudyRunData coarse = done_run("0.05", 1, 5.0, 5e6, c()), fine = done_run("0.02", 1, 4.0, 4e6, c());
  coarse.dt_s = 5e-6;
  fine.dt_s = 2e-6;
  const Study s = analyse({coarse, fine});
  EXPECT_EQ(s.reference_index, 1);
}

// Two different schemes of the same orders (verlet_corrected, verlet_extrapolated: (2, 2)): the study
// cannot tell which is more accurate and asks for --reference; with it, it runs.
TEST(JobsStudy, AutoReferenceRefusesWhenTheSchemesCannotBeRanked) {
  const std::string integrator = "/run/integrator";
  const auto run = [&](const std::string& scheme, std::uint64_t seed) {
    StudyRunData r = done_run("0.02", seed, 1.0, 1e5, {sampled(0, 0.1, 1.0, expo(1.0))});
    r.setting = {{integrator, "\"" + scheme + "\""}};
    return r;
  };
  const std::vector<StudyRunData> runs{run("verlet_corrected", 1), run("verlet_extrapolated", 2), run("velocity_verlet", 3)};
  try {
    analyse_study("s", 1, {integrator}, runs, {});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("verlet_corrected and verlet_extrapolated"), std::string::npos) << m;
    EXPECT_NE(m.find("--reference"), std::string::npos) << m;
  }
  StudyOptions o;
  o.reference = {{"integrator", "verlet_extrapolated"}};
  EXPECT_EQ(analyse_study("s", 1, {integrator}, runs, o).reference_index, 1);
}

// A sweep over physical parameters only is not a study: an error that says so.
TEST(JobsStudy, PhysicalSweepIsRefused) {
  const std::string f = "/motion/frequency_hz";
  StudyRunData a = done_run("20", 1, 1.0, 1e5, {sampled(0, 0.1, 1.0, expo(1.0))});
  StudyRunData b = done_run("30", 2, 1.0, 1e5, {sampled(0, 0.1, 1.0, expo(2.0))});
  a.setting = {{f, "20"}};
  b.setting = {{f, "30"}};
  try {
    analyse_study("phys", 1, {f}, {a, b}, {});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("not a study"), std::string::npos) << m;
    EXPECT_NE(m.find("physical parameters"), std::string::npos) << m;
    EXPECT_NE(m.find("/motion/frequency_hz"), std::string::npos) << m;
  }
  StudyOptions o;
  o.reference = {{f, "20"}};
  StudyRunData c = a;
  c.setting.emplace_back(kAxis, "0.02");
  EXPECT_THROW(analyse_study("mixed", 1, {f, kAxis}, {c}, o), std::invalid_argument);  // physical axis as reference
  EXPECT_TRUE(is_numerical_setting("/run/neighbor_skin_m"));
  EXPECT_TRUE(is_numerical_setting("/material/particle_wall/collision_time_s"));
  EXPECT_TRUE(is_numerical_setting("/particles/classes/1/shape/sphere_count"));
  EXPECT_FALSE(is_numerical_setting("/particles/classes/1/diameter_m"));
  EXPECT_FALSE(is_numerical_setting("/material/particle_wall/restitution"));
  EXPECT_FALSE(is_numerical_setting("/deck/surface/aperture_m"));
}

// Physical x numerical axes: each operating point is compared with its own reference (finest
// dt/t_c at that frequency); the curves of different frequencies differ by far more than the
// tolerance but never enter each other's errors.
TEST(JobsStudy, MixedSweepHasAReferencePerOperatingPoint) {
  const std::string f = "/motion/frequency_hz";
  const auto run = [&](const std::string& hz, const std::string& fraction, double dt_s, double k, double offset) {
    StudyRunData r = done_run(fraction, 1, 1.0, 1e5, {sampled(0, 0.1, 1.0, expo(k, offset))});
    r.setting = {{kAxis, fraction}, {f, hz}};
    r.dt_s = dt_s;
    return r;
  };
  const std::vector<StudyRunData> runs{run("20", "0.02", 2e-6, 1.0, 0.0), run("20", "0.1", 1e-5, 1.0, 0.01),
                                       run("30", "0.02", 2e-6, 3.0, 0.0), run("30", "0.1", 1e-5, 3.0, 0.03)};
  const Study s = analyse_study("m", 1, {kAxis, f}, runs, {});
  EXPECT_EQ(s.physical_axes, std::vector<std::string>{f});
  EXPECT_EQ(s.references, (std::vector<int>{0, 2}));
  EXPECT_EQ(s.settings[0].verdict, Verdict::reference);
  EXPECT_EQ(s.settings[2].verdict, Verdict::reference);
  EXPECT_EQ(s.settings[1].reference, 0);
  EXPECT_EQ(s.settings[3].reference, 2);
  EXPECT_NEAR(s.settings[1].max_abs_delta_r, 0.01, 1e-12);
  EXPECT_NEAR(s.settings[3].max_abs_delta_r, 0.03, 1e-12);
  EXPECT_EQ(s.settings[1].verdict, Verdict::ok);
  EXPECT_EQ(s.settings[3].verdict, Verdict::wrong);
  StudyOptions o;
  o.reference = {{kAxis, "0.1"}};  // applied at every operating point
  const Study g = analyse_study("m", 1, {kAxis, f}, runs, o);
  EXPECT_EQ(g.references, (std::vector<int>{1, 3}));
}

}  // namespace
}  // namespace sievebench::jobs
