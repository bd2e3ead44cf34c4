// The packing group of a shared settle: which fields split groups and which do not, proof that the
// settle really does not read each field the group key leaves out (the saved beds are equal bit for
// bit), the scenes that cannot share a settle, and the sweep key "settle" (values, pointers,
// resolved document, the member that settles for its group).
#include "jobs/documents/settle_group.h"

#include <gtest/gtest.h>

#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"
#include "jobs/documents/sweep_spec.h"
#include "jobs/io/canonical.h"
#include "solver/deck/deck_motion.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

// 120 monodisperse 3 mm spheres with friction, dropped from up to 12 mm onto a 60 x 60 mm plate and
// settled for 0.04 s: small enough for a unit test, with enough contacts that a change reaching the
// settle shows in the bed.
solver::Scene small_bed() {
  solver::Scene s = solver::testing::base_scene();
  s.run.threads = 1;
  s.particles.classes[0].count = 120;
  s.particles.packing = solver::RandomPacking{0.5e-3, 0.012, 0.05e-3, 100000};
  s.motion = solver::LinearMotion{25.0, 2.0e-3, 0.7853981633974483};
  s.run.settle_time_s = 0.04;
  s.run.simulated_time_s = 0.02;
  s.run.output_interval_s = 0.005;
  return s;
}

json canonical_of(const solver::Scene& s) { return scene_to_json(s); }

// The bed when settling ends (the state a shared settle stores).
solver::SavedState settled_bed(const solver::Scene& s) {
  solver::SavedState out;
  bool saved = false;
  solver::RunHooks hooks;
  hooks.save_state_at_s = 0.0;
  hooks.on_state = [&](const solver::SavedState& st) {
    out = st;
    saved = true;
  };
  hooks.progress_every_steps = 1;
  hooks.on_progress = [&](const solver::Progress&) { return !saved; };
  solver::run(s, hooks);
  EXPECT_TRUE(saved);
  return out;
}

TEST(SettleGroup, FieldsTheSettleReadsSplitGroups) {
  const solver::Scene base = small_bed();
  const std::string key = settle_group_key(canonical_of(base));
  std::vector<std::pair<std::string, solver::Scene>> variants;
  auto add = [&](std::string what, auto edit) {
    solver::Scene s = base;
    edit(s);
    variants.emplace_back(std::move(what), s);
  };
  add("seed", [](solver::Scene& s) { s.run.seed = 2; });
  add("settle time", [](solver::Scene& s) { s.run.settle_time_s = 0.05; });
  add("class count", [](solver::Scene& s) { s.particles.classes[0].count = 121; });
  add("density", [](solver::Scene& s) { s.particles.density_kg_m3 = 2600.0; });
  add("restitution", [](solver::Scene& s) { s.material.particle_particle.restitution = 0.6; });
  add("friction", [](solver::Scene& s) { s.material.particle_wall.friction = 0.4; });
  add("aperture", [](solver::Scene& s) { s.deck.surface = solver::PunchedPlate{4.0e-3, 1.0e-3, solver::HoleShape::square, 0.0}; });
  add("inclination", [](solver::Scene& s) { s.deck.inclination_rad = 0.1; });
  add("gravity", [](solver::Scene& s) { s.gravity_m_s2 = 9.8; });
  add("time step", [](solver::Scene& s) { s.run.time_step = solver::ContactTimeFraction{0.04}; });
  add("integrator", [](solver::Scene& s) { s.run.integrator = solver::IntegratorKind::symplectic_euler; });
  add("skin", [](solver::Scene& s) { s.run.neighbor_skin_m = 0.5e-3; });
  add("packing box", [](solver::Scene& s) { s.particles.packing = solver::RandomPacking{0.5e-3, 0.013, 0.05e-3, 100000}; });
  for (const auto& [what, s] : variants) EXPECT_NE(settle_group_key(canonical_of(s)), key) << what;
}

TEST(SettleGroup, FieldsTheSettleDoesNotReadKeepTheGroup) {
  const solver::Scene base = small_bed();
  const std::string key = settle_group_key(canonical_of(base));
  solver::Scene s = base;
  s.motion = solver::CircularMotion{30.0, 1.5e-3};
  s.run.simulated_time_s = 0.5;
  s.run.output_interval_s = 0.01;
  s.run.threads = 2;
  s.output.sieve_intervals_m = {0.001, 0.004};
  json doc = canonical_of(s);
  doc["name"] = "another name";
  EXPECT_EQ(settle_group_key(doc), key);
  // The case key sees every one of them.
  EXPECT_NE(canonical_dump(doc), canonical_dump(canonical_of(base)));
}

// Every field the key leaves out, changed one at a time: the settle ends in the same bed, bit for
// bit. The speed limit is the one exception, by design: the engine derives it from the deck's peak
// speed, and it is a threshold of the instability check, not a force; with_shared_bed
// (jobs/execution/shared_settle.h) gives each job its own (tests/jobs/execution/shared_settle_test.cpp).
TEST(SettleGroup, EachLeftOutFieldIsNotReadDuringTheSettle) {
  const solver::Scene base = small_bed();
  const solver::SavedState reference = settled_bed(base);
  ASSERT_EQ(reference.free_spheres, 120);
  ASSERT_FALSE(reference.pairs.empty());
  std::vector<std::pair<std::string, solver::Scene>> variants;
  auto add = [&](std::string what, auto edit) {
    solver::Scene s = base;
    edit(s);
    variants.emplace_back(std::move(what), s);
  };
  add("/motion (amplitude, frequency)", [](solver::Scene& s) { s.motion = solver::LinearMotion{31.0, 3.0e-3, 0.6}; });
  add("/motion (type)", [](solver::Scene& s) { s.motion = solver::CircularMotion{20.0, 1.0e-3}; });
  add("/run/simulated_time_s", [](solver::Scene& s) { s.run.simulated_time_s = 0.07; });
  add("/run/output_interval_s", [](solver::Scene& s) { s.run.output_interval_s = 0.002; });
  add("/run/threads", [](solver::Scene& s) { s.run.threads = 2; });
  add("/output", [](solver::Scene& s) { s.output.sieve_intervals_m = {0.001, 0.0025, 0.004}; });
  // /name is not part of solver::Scene at all (the parser drops it).
  for (const auto& [what, s] : variants) {
    ASSERT_EQ(settle_group_key(canonical_of(s)), settle_group_key(canonical_of(base))) << what;
    solver::SavedState bed = settled_bed(s);
    bed.speed_limit_m_s = reference.speed_limit_m_s;
    EXPECT_TRUE(bed == reference) << what << " changed the settled bed";
  }
  // The comparison can fail: a field the key keeps changes the bed.
  solver::Scene other = base;
  other.material.particle_particle.restitution = 0.6;
  solver::SavedState bed = settled_bed(other);
  bed.speed_limit_m_s = reference.speed_limit_m_s;
  EXPECT_FALSE(bed == reference);
}

TEST(SettleGroup, ScenesThatCannotShareASettleNameTheirField) {
  auto pointers = [](const solver::Scene& s) {
    std::vector<std::string> out;
    for (const solver::Problem& p : shared_settle_problems(s)) out.push_back(p.pointer);
    return out;
  };
  solver::Scene s = small_bed();
  EXPECT_TRUE(pointers(s).empty());
  s.run.integrator = solver::IntegratorKind::gear5;
  EXPECT_EQ(pointers(s), std::vector<std::string>{"/run/integrator"});
  s = small_bed();
  s.run.settle_time_s = 0.0;
  EXPECT_EQ(pointers(s), std::vector<std::string>{"/run/settle_time_s"});
  s = small_bed();
  s.run.resolution = solver::AutoResolution{};
  EXPECT_EQ(pointers(s), std::vector<std::string>{"/run/resolution"});
}

json shared_sweep() {
  return {{"name", "shared"},
          {"base", example_scene_json()},
          {"axes", {{{"path", "/motion/frequency_hz"}, {"values", {30, 20, 25}}}}},
          {"settle", "shared"}};
}

std::vector<Problem> problems_of(const json& doc) {
  try {
    expand(parse_sweep(doc, {}));
  } catch (const ProblemsError& e) {
    return e.problems();
  }
  return {};
}

TEST(SettleGroupSweep, BadValuesOfTheKeyAreProblemsAtSettle) {
  for (const json& bad : {json("sometimes"), json(1), json(true), json::array()}) {
    json doc = shared_sweep();
    doc["settle"] = bad;
    const std::vector<Problem> p = problems_of(doc);
    ASSERT_EQ(p.size(), 1u) << bad.dump();
    EXPECT_EQ(p[0].pointer, "/settle") << bad.dump();
  }
  json doc = shared_sweep();
  doc["settle"] = "sometimes";
  EXPECT_NE(problems_of(doc)[0].message.find("\"own\", \"shared\""), std::string::npos) << problems_of(doc)[0].message;
}

TEST(SettleGroupSweep, ASceneThatCannotShareIsAProblemOfEachCase) {
  json doc = shared_sweep();
  doc["base"]["run"]["integrator"] = "gear5";
  const std::vector<Problem> p = problems_of(doc);
  ASSERT_EQ(p.size(), 3u);
  for (const Problem& q : p) {
    EXPECT_EQ(q.pointer, "/run/integrator");
    EXPECT_FALSE(q.context.empty());
  }
  doc["settle"] = "own";
  EXPECT_TRUE(problems_of(doc).empty());
}

TEST(SettleGroupSweep, SharedJobsNameOneGroupAndTheSlowestMemberSettles) {
  const SweepSpec spec = parse_sweep(shared_sweep(), {});
  EXPECT_EQ(spec.settle, SettleMode::shared);
  const std::vector<JobSpec> jobs = expand(spec);
  ASSERT_EQ(jobs.size(), 3u);
  for (const JobSpec& j : jobs) EXPECT_EQ(j.settle_group, jobs[0].settle_group);
  EXPECT_FALSE(jobs[0].settle_group.empty());
  const std::vector<db::NewSettle> settles = settle_records(jobs);
  ASSERT_EQ(settles.size(), 1u);
  EXPECT_EQ(settles[0].group_hash, jobs[0].settle_group);
  EXPECT_EQ(settles[0].scene_json, jobs[1].scene_json);  // 20 Hz: the lowest deck speed
  EXPECT_EQ(to_new_job(jobs[2]).settle_group, jobs[2].settle_group);
  // The resolved document records the key when shared and round-trips.
  const json resolved = resolved_document(spec);
  EXPECT_EQ(resolved.at("settle"), "shared");
  EXPECT_EQ(resolved_document(parse_sweep(resolved, {})), resolved);
  // Two seeds are two groups (a random packing is drawn from the seed).
  json doc = shared_sweep();
  doc["seeds"] = {1, 2};
  const std::vector<JobSpec> seeded = expand(parse_sweep(doc, {}));
  EXPECT_EQ(settle_records(seeded).size(), 2u);
}

TEST(SettleGroupSweep, OwnSettleIsTheDefaultAndLeavesTheResolvedSpecAsBefore) {
  json doc = shared_sweep();
  doc.erase("settle");
  const SweepSpec spec = parse_sweep(doc, {});
  EXPECT_EQ(spec.settle, SettleMode::own);
  EXPECT_FALSE(resolved_document(spec).contains("settle"));
  const std::vector<JobSpec> jobs = expand(spec);
  for (const JobSpec& j : jobs) EXPECT_TRUE(j.settle_group.empty());
  EXPECT_TRUE(settle_records(jobs).empty());
  doc["settle"] = "own";
  EXPECT_EQ(resolved_document(parse_sweep(doc, {})), resolved_document(spec));
}

}  // namespace
}  // namespace sievebench::jobs
