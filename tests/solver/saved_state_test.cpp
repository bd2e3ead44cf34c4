// Saved beds: a restored state continues bitwise identically to the uninterrupted run (after
// settling and in mid-vibration, spheres and clumps, with friction histories), the file round-trips
// exactly, and broken files are errors naming the file and line without quoting it.
#include "solver/saved_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "solver/message_number.h"
#include "solver/sanity.h"
#include "solver/simulation.h"
#include "test_scenes.h"

namespace sievebench::solver {
namespace {

// 3 mm spheres and 3 mm dumbbells on a vibrating 5 mm plate, with friction (tangential springs):
// a crowded monolayer, so that the settled bed has many sphere-sphere and wall contacts.
Scene bed_scene() {
  Scene s = testing::base_scene();
  s.particles.classes[0].count = 250;
  SizeClass d;
  d.name = "dumbbells";
  d.diameter_m = 3.0e-3;
  d.count = 50;
  d.shape = DumbbellShape{0.8};
  s.particles.classes.push_back(d);
  s.particles.packing = RandomPacking{0.5e-3, 0.012, 0.05e-3, 100000};  // low fill box: landed after 0.05 s
  s.motion = LinearMotion{25.0, 2.0e-3, 0.7853981633974483};
  s.run.settle_time_s = 0.08;
  s.run.simulated_time_s = 0.12;
  s.run.output_interval_s = 0.005;
  return s;
}

SavedState capture(const Scene& s, double at_s, RunResult* result = nullptr) {
  SavedState out;
  RunHooks hooks;
  hooks.save_state_at_s = at_s;
  hooks.on_state = [&](const SavedState& st) { out = st; };
  RunResult r = run(s, hooks);
  if (result) *result = std::move(r);
  return out;
}

Scene from_state(Scene s, const SavedState& st) {
  std::ostringstream text;
  write_saved_state(st, text);
  std::istringstream in(text.str());
  s.particles.packing = StatePacking{text.str(), "bed.state", read_saved_state(in, "bed.state")};
  s.run.settle_time_s = 0.0;
  return s;
}

void expect_same_samples_from(const RunResult& full, const RunResult& part, double t0) {
  size_t k = 0;
  while (k < full.samples.size() && full.samples[k].t_s < t0 - 1e-12) ++k;
  ASSERT_EQ(full.samples.size() - k, part.samples.size());
  for (size_t i = 0; i < part.samples.size(); ++i, ++k) {
    EXPECT_EQ(full.samples[k].t_s, part.samples[i].t_s);
    EXPECT_EQ(full.samples[k].mass_kg, part.samples[i].mass_kg) << "t = " << part.samples[i].t_s;
    EXPECT_EQ(full.samples[k].count, part.samples[i].count);
    EXPECT_EQ(full.samples[k].kinetic_energy_j, part.samples[i].kinetic_energy_j) << "t = " << part.samples[i].t_s;
  }
}

TEST(SolverSavedState, FileRoundTripsExactly) {
  const SavedState st = capture(bed_scene(), 0.0);
  ASSERT_FALSE(st.spheres.empty());
  ASSERT_FALSE(st.bodies.empty());
  ASSERT_FALSE(st.pairs.empty());  // a settled bed has contacts
  std::ostringstream text;
  write_saved_state(st, text);
  std::istringstream in(text.str());
  EXPECT_EQ(read_saved_state(in, "x"), st);
}

TEST(SolverSavedState, RestoredAfterSettlingContinuesBitwise) {
  const Scene s = bed_scene();
  RunResult full;
  const SavedState st = capture(s, 0.0, &full);
  ASSERT_EQ(full.stop_reason, StopReason::completed);
  ASSERT_LT(full.samples.back().count[0], full.classes[0].initial_count);  // something passed
  const RunResult resumed = run(from_state(s, st));
  ASSERT_EQ(resumed.stop_reason, StopReason::completed);
  EXPECT_EQ(resumed.diagnostics.dt_s, full.diagnostics.dt_s);
  EXPECT_EQ(resumed.classes[0].initial_mass_kg, full.classes[0].initial_mass_kg);
  expect_same_samples_from(full, resumed, 0.0);
  ASSERT_EQ(resumed.passages.size(), full.passages.size());
  for (size_t i = 0; i < full.passages.size(); ++i) {
    EXPECT_EQ(resumed.passages[i].particle_id, full.passages[i].particle_id);
    EXPECT_EQ(resumed.passages[i].t_s, full.passages[i].t_s);
    EXPECT_EQ(resumed.passages[i].deck_contacts, full.passages[i].deck_contacts);
  }
}

TEST(SolverSavedState, RestoredInMidVibrationContinuesBitwise) {
  const Scene s = bed_scene();
  RunResult full;
  const double t_save = 0.05;
  const SavedState st = capture(s, t_save, &full);
  ASSERT_EQ(st.phase, SavedPhase::vibrate);
  const RunResult resumed = run(from_state(s, st));
  ASSERT_EQ(resumed.stop_reason, StopReason::completed);
  EXPECT_EQ(resumed.classes[1].initial_count, full.classes[1].initial_count);
  expect_same_samples_from(full, resumed, st.t_s);
  size_t k = 0;
  while (k < full.passages.size() && full.passages[k].t_s <= st.t_s) ++k;
  ASSERT_EQ(resumed.passages.size(), full.passages.size() - k);
  for (size_t i = 0; i < resumed.passages.size(); ++i, ++k) {
    EXPECT_EQ(resumed.passages[i].particle_id, full.passages[k].particle_id);
    EXPECT_EQ(resumed.passages[i].t_s, full.passages[k].t_s);
  }
}

// A bed settled in one scene can be shaken in another (only the drive differs here).
TEST(SolverSavedState, SettledBedServesAnotherOperatingPoint) {
  Scene s = bed_scene();
  const SavedState st = capture(s, 0.0);
  Scene other = from_state(s, st);
  other.motion = LinearMotion{30.0, 1.5e-3, 0.7};
  const RunResult r = run(other);
  EXPECT_EQ(r.stop_reason, StopReason::completed);
  EXPECT_EQ(r.diagnostics.settle_steps, 0);
  EXPECT_EQ(r.classes[0].initial_count + r.classes[1].initial_count, static_cast<int>(st.free_spheres + st.bodies.size()));
}

// The plausibility warnings of a scene that starts from a saved bed read the bed's particles (they
// used to throw std::bad_variant_access): the impact-overlap check takes its fall height from the
// highest saved centre. The deck barely moves, so that the impact speed is sqrt(2 g h_max), and the
// wall is soft, so that the warning fires and names that speed.
TEST(SolverSavedState, SanityWarningsReadTheSavedBed) {
  const SavedState st = capture(bed_scene(), 0.0);
  Scene s = bed_scene();
  s.material.particle_wall.law = LinearSpringParams{20.0, std::nullopt, 2.0 / 7.0};
  s.motion = LinearMotion{25.0, 1.0e-6, 0.7853981633974483};
  const Scene restored = from_state(s, st);
  ASSERT_TRUE(validate(restored).empty());
  double h_max = 0.0;
  for (const PlacedParticle& q : saved_state_particles(st)) h_max = std::max(h_max, q.z_m);
  ASSERT_GT(h_max, 0.0);
  std::vector<Problem> warnings;
  ASSERT_NO_THROW(warnings = sanity_warnings(restored));
  const std::string speed = "impact speed " + message_number(std::sqrt(2.0 * s.gravity_m_s2 * h_max)) + " m/s";
  bool found = false;
  for (const Problem& w : warnings) found = found || w.message.find(speed) != std::string::npos;
  EXPECT_TRUE(found) << "no overlap warning at " << speed;
}

// Broken files: "SOURCE:LINE: what", the line's text never quoted.
TEST(SolverSavedState, BrokenFilesNameFileAndLineWithoutQuotingThem) {
  std::ostringstream good;
  write_saved_state(capture(bed_scene(), 0.0), good);
  const std::string text = good.str();
  auto error_of = [](const std::string& t) -> std::string {
    std::istringstream in(t);
    try {
      read_saved_state(in, "bed.state");
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  auto line_start = [&](int line) {
    size_t at = 0;
    for (int i = 1; i < line; ++i) at = text.find('\n', at) + 1;
    return at;
  };
  // Line 1: the magic and version.
  EXPECT_EQ(error_of("SECRET-TOKEN 1\n").rfind("bed.state:1: expected a 'sievebench-state' record", 0), 0u);
  EXPECT_EQ(error_of("sievebench-state 7\n").rfind("bed.state:1: state format version 7", 0), 0u);
  // A number replaced by text in the first sphere record (line 8 + classes + 1).
  // Lines 1-8: magic, phase, step, t_s, dt_s, speed_limit_m_s, max_overlap_ratio, classes; 9-10 the
  // two classes; 11 "intervals 0"; 12 "spheres"; the first sphere record is line 13.
  const int sphere_line = 13;
  std::string bad = text;
  const size_t at = line_start(sphere_line);
  ASSERT_EQ(bad.compare(at, 2, "s "), 0) << "layout of the header changed";
  const size_t field = bad.find(' ', bad.find(' ', bad.find(' ', bad.find(' ', at) + 1) + 1) + 1) + 1;  // radius
  bad.replace(field, bad.find(' ', field) - field, "SECRET-TOKEN");
  const std::string e = error_of(bad);
  EXPECT_EQ(e.rfind("bed.state:" + std::to_string(sphere_line) + ": field radius_m: expected a number", 0), 0u) << e;
  EXPECT_EQ(e.find("SECRET"), std::string::npos);
  // Truncated file.
  const std::string cut = text.substr(0, line_start(sphere_line + 3));
  EXPECT_NE(error_of(cut).find(": unexpected end of file"), std::string::npos) << error_of(cut);
  // A pair index beyond the spheres.
  std::string pairs = text;
  const size_t c = pairs.find("\nc ");
  ASSERT_NE(c, std::string::npos);
  pairs.replace(c + 3, pairs.find(' ', c + 3) - (c + 3), "999999");
  EXPECT_NE(error_of(pairs).find("field i: 999999 outside"), std::string::npos) << error_of(pairs);
  EXPECT_EQ(error_of(text), "");
}

// Sieve intervals across a save in mid-vibration: the state carries each interval's load at t = 0,
// so the resumed run reports the same interval loads and curves as the uninterrupted one (bitwise).
TEST(SolverSavedState, RestoredInMidVibrationKeepsTheIntervalLoads) {
  Scene s = bed_scene();
  s.output.sieve_intervals_m = {2.0e-3, 2.9e-3, 3.1e-3, 4.0e-3};  // the 3 mm classes fall in the middle one
  RunResult full;
  const SavedState st = capture(s, 0.05, &full);
  ASSERT_EQ(st.phase, SavedPhase::vibrate);
  ASSERT_EQ(st.interval_loads.size(), 6u);  // 2 classes x 3 intervals, class-major
  EXPECT_EQ(st.interval_loads[1].initial_count, full.classes[0].initial_count);
  EXPECT_EQ(st.interval_loads[4].initial_mass_kg, full.classes[1].initial_mass_kg);
  EXPECT_EQ(st.interval_loads[0].initial_count, 0);
  std::ostringstream text;
  write_saved_state(st, text);
  std::istringstream in(text.str());
  EXPECT_EQ(read_saved_state(in, "x"), st);  // the loads round-trip exactly

  const Scene resumed_scene = from_state(s, st);
  EXPECT_TRUE(validate(resumed_scene).empty());
  const RunResult resumed = run(resumed_scene);
  ASSERT_EQ(resumed.stop_reason, StopReason::completed);
  ASSERT_EQ(resumed.intervals.size(), full.intervals.size());
  for (size_t j = 0; j < full.intervals.size(); ++j) {
    EXPECT_EQ(resumed.intervals[j].initial_count, full.intervals[j].initial_count) << "interval " << j;
    EXPECT_EQ(resumed.intervals[j].initial_mass_kg, full.intervals[j].initial_mass_kg) << "interval " << j;
  }
  size_t k = 0;
  while (k < full.samples.size() && full.samples[k].t_s < st.t_s - 1e-12) ++k;
  ASSERT_EQ(full.samples.size() - k, resumed.samples.size());
  for (size_t i = 0; i < resumed.samples.size(); ++i, ++k)
    EXPECT_EQ(resumed.samples[i].interval_mass_kg, full.samples[k].interval_mass_kg) << "t = " << resumed.samples[i].t_s;

  // Other intervals, or none saved: the loads are unknown, which is a problem at the intervals.
  Scene other = resumed_scene;
  other.output.sieve_intervals_m = {2.0e-3, 3.5e-3, 4.0e-3};
  auto problems = validate(other);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].pointer, "/output/sieve_intervals_m");
  EXPECT_NE(problems[0].message.find("other sieve intervals"), std::string::npos) << problems[0].message;
  Scene none = bed_scene();
  const SavedState without = capture(none, 0.05);
  none = from_state(none, without);
  none.output.sieve_intervals_m = s.output.sieve_intervals_m;
  problems = validate(none);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].pointer, "/output/sieve_intervals_m");
  EXPECT_NE(problems[0].message.find("no sieve intervals"), std::string::npos) << problems[0].message;
}

// Version 1 files (before the `intervals` record) still read, as the same state without loads.
TEST(SolverSavedState, VersionOneFilesStillRead) {
  const SavedState st = capture(bed_scene(), 0.05);
  ASSERT_TRUE(st.interval_loads.empty());
  std::ostringstream out;
  write_saved_state(st, out);
  std::string text = out.str();
  ASSERT_EQ(text.rfind("sievebench-state 2\n", 0), 0u);
  text.replace(0, 18, "sievebench-state 1");
  const size_t at = text.find("\nintervals 0\n");
  ASSERT_NE(at, std::string::npos);
  text.erase(at + 1, 12);
  std::istringstream in(text);
  EXPECT_EQ(read_saved_state(in, "old.state"), st);
}

// A state whose classes are not the scene's is a scene problem at the packing path.
TEST(SolverSavedState, ClassMismatchIsASceneProblem) {
  const Scene s = bed_scene();
  Scene other = from_state(s, capture(s, 0.0));
  other.particles.classes[1].name = "rods";
  const auto problems = validate(other);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].pointer, "/particles/packing/path");
}

}  // namespace
}  // namespace sievebench::solver
