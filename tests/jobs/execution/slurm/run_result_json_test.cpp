#include "jobs/execution/slurm/run_result_json.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

#include "jobs/execution/slurm/format_error.h"
#include "tests/jobs/execution/slurm/sample_run_result.h"

namespace sievebench::jobs {
namespace {

using slurm::FormatError;

// Bitwise equality (NaN == NaN, -0 != +0): the round trip must be exact, not merely close.
void expect_same_bits(double a, double b, const char* what) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b)) << what << ": " << a << " vs " << b;
}

void expect_identical(const solver::RunResult& a, const solver::RunResult& b) {
  ASSERT_EQ(a.classes.size(), b.classes.size());
  for (std::size_t i = 0; i < a.classes.size(); ++i) {
    EXPECT_EQ(a.classes[i].name, b.classes[i].name);
    expect_same_bits(a.classes[i].diameter_m, b.classes[i].diameter_m, "diameter_m");
    expect_same_bits(a.classes[i].sieve_diameter_m, b.classes[i].sieve_diameter_m, "sieve_diameter_m");
    expect_same_bits(a.classes[i].volume_equivalent_diameter_m, b.classes[i].volume_equivalent_diameter_m,
                     "volume_equivalent_diameter_m");
    EXPECT_EQ(a.classes[i].member_spheres, b.classes[i].member_spheres);
    expect_same_bits(a.classes[i].particle_mass_kg, b.classes[i].particle_mass_kg, "particle_mass_kg");
    EXPECT_EQ(a.classes[i].initial_count, b.classes[i].initial_count);
    expect_same_bits(a.classes[i].initial_mass_kg, b.classes[i].initial_mass_kg, "initial_mass_kg");
  }
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    expect_same_bits(a.samples[i].t_s, b.samples[i].t_s, "t_s");
    ASSERT_EQ(a.samples[i].mass_kg.size(), b.samples[i].mass_kg.size());
    for (std::size_t k = 0; k < a.samples[i].mass_kg.size(); ++k) {
      expect_same_bits(a.samples[i].mass_kg[k], b.samples[i].mass_kg[k], "mass_kg");
    }
    EXPECT_EQ(a.samples[i].count, b.samples[i].count);
    expect_same_bits(a.samples[i].kinetic_energy_j, b.samples[i].kinetic_energy_j, "kinetic_energy_j");
    ASSERT_EQ(a.samples[i].interval_mass_kg.size(), b.samples[i].interval_mass_kg.size());
    for (std::size_t j = 0; j < a.samples[i].interval_mass_kg.size(); ++j) {
      expect_same_bits(a.samples[i].interval_mass_kg[j], b.samples[i].interval_mass_kg[j], "interval_mass_kg");
    }
    EXPECT_EQ(a.samples[i].interval_count, b.samples[i].interval_count);
  }
  ASSERT_EQ(a.intervals.size(), b.intervals.size());
  for (std::size_t j = 0; j < a.intervals.size(); ++j) {
    EXPECT_EQ(a.intervals[j].size_class, b.intervals[j].size_class);
    expect_same_bits(a.intervals[j].lower_m, b.intervals[j].lower_m, "lower_m");
    expect_same_bits(a.intervals[j].upper_m, b.intervals[j].upper_m, "upper_m");
    EXPECT_EQ(a.intervals[j].initial_count, b.intervals[j].initial_count);
    expect_same_bits(a.intervals[j].initial_mass_kg, b.intervals[j].initial_mass_kg, "interval initial_mass_kg");
  }
  ASSERT_EQ(a.passages.size(), b.passages.size());
  for (std::size_t i = 0; i < a.passages.size(); ++i) {
    EXPECT_EQ(a.passages[i].particle_id, b.passages[i].particle_id);
    EXPECT_EQ(a.passages[i].size_class, b.passages[i].size_class);
    expect_same_bits(a.passages[i].t_s, b.passages[i].t_s, "passage t_s");
  }
  const auto& da = a.diagnostics;
  const auto& db = b.diagnostics;
  EXPECT_EQ(da.steps, db.steps);
  EXPECT_EQ(da.settle_steps, db.settle_steps);
  EXPECT_EQ(da.particle_steps, db.particle_steps);
  EXPECT_EQ(da.sphere_steps, db.sphere_steps);
  EXPECT_EQ(da.neighbor_rebuilds, db.neighbor_rebuilds);
  for (auto m : {&solver::Diagnostics::dt_s, &solver::Diagnostics::min_contact_time_s,
                 &solver::Diagnostics::max_overlap_ratio, &solver::Diagnostics::sphere_steps_per_s,
                 &solver::Diagnostics::settle_wall_s,
                 &solver::Diagnostics::settle_cpu_s, &solver::Diagnostics::vibrate_wall_s,
                 &solver::Diagnostics::vibrate_cpu_s, &solver::Diagnostics::wall_time_s,
                 &solver::Diagnostics::cpu_time_s, &solver::Diagnostics::particle_steps_per_s,
                 &solver::Diagnostics::pass_plane_z_m, &solver::Diagnostics::neighbor_skin_m}) {
    expect_same_bits(da.*m, db.*m, "diagnostics");
  }
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  ASSERT_EQ(a.instability.has_value(), b.instability.has_value());
  if (a.instability) {
    expect_same_bits(a.instability->t_s, b.instability->t_s, "instability t_s");
    EXPECT_EQ(a.instability->particle_id, b.instability->particle_id);
    EXPECT_EQ(a.instability->cause, b.instability->cause);
  }
}

TEST(SlurmRunResultJson, ExactRoundTripThroughText) {
  const solver::RunResult original = slurm::testing::sample_run_result();
  const std::string text = run_result_to_json(original).dump();
  expect_identical(original, run_result_from_json(nlohmann::json::parse(text)));
}

TEST(SlurmRunResultJson, RandomDoublesRoundTripBitExactly) {
  std::mt19937_64 rng(20240513);
  solver::RunResult r;
  r.classes = {slurm::testing::sphere_class("a", 1e-3, 1e-6, 1, 1e-6)};
  for (int i = 0; i < 2000; ++i) {
    double v = std::bit_cast<double>(rng());
    if (!std::isfinite(v)) v = -0.0;
    r.samples.push_back({v, {std::bit_cast<double>(rng() >> 2)}, {i}, 0.0, {}, {}});
  }
  expect_identical(r, run_result_from_json(nlohmann::json::parse(run_result_to_json(r).dump())));
}

TEST(SlurmRunResultJson, EmptyResultWithoutInstability) {
  const solver::RunResult empty;
  const auto back = run_result_from_json(run_result_to_json(empty));
  expect_identical(empty, back);
  EXPECT_TRUE(run_result_to_json(empty).at("instability").is_null());
}

std::string error_pointer(const nlohmann::json& doc) {
  try {
    run_result_from_json(doc);
  } catch (const FormatError& e) {
    return e.pointer();
  }
  return "(no error)";
}

// Sieve intervals travel in the result file too (the Slurm path stores what a local worker does);
// a file without them stays valid, and interval values without /intervals are refused.
TEST(SlurmRunResultJson, SieveIntervalsRoundTripBitExactly) {
  std::mt19937_64 rng(20261217);
  solver::RunResult r;
  r.classes = {slurm::testing::sphere_class("a", 3e-3, 1e-6, 2, 2e-6)};
  r.intervals = {{0, 0.002, 0.003, 1, 1e-6}, {0, 0.003, 0.004, 1, 1e-6}};
  for (int i = 0; i < 50; ++i) {
    const double m0 = std::bit_cast<double>(rng() >> 2), m1 = std::bit_cast<double>(rng() >> 2);
    r.samples.push_back({0.01 * i, {m0 + m1}, {2}, 0.0, {m0, m1}, {1, 1}});
  }
  const nlohmann::json doc = run_result_to_json(r);
  expect_identical(r, run_result_from_json(nlohmann::json::parse(doc.dump())));
  nlohmann::json stray = run_result_to_json(slurm::testing::sample_run_result());
  stray["samples"][0]["interval_count"] = {1};
  EXPECT_EQ(error_pointer(stray), "/samples/0/interval_count");
  nlohmann::json short_row = doc;
  short_row["samples"][3]["interval_mass_kg"] = {1e-6};
  EXPECT_EQ(error_pointer(short_row), "/samples/3/interval_mass_kg");
}

TEST(SlurmRunResultJson, BadDocumentsNameTheField) {
  const nlohmann::json good = run_result_to_json(slurm::testing::sample_run_result());
  nlohmann::json doc = good;
  doc["diagnostics"].erase("dt_s");
  EXPECT_EQ(error_pointer(doc), "/diagnostics/dt_s");
  doc = good;
  doc["samples"][2]["mass_kg"] = nlohmann::json::array({1.0});
  EXPECT_EQ(error_pointer(doc), "/samples/2/mass_kg");
  doc = good;
  doc["classes"][1]["initial_count"] = 1.5;
  EXPECT_EQ(error_pointer(doc), "/classes/1/initial_count");
  doc = good;
  doc["passages"]["t_s"].erase(0);
  EXPECT_EQ(error_pointer(doc), "/passages/t_s");
  doc = good;
  doc["stop_reason"] = "exploded";
  EXPECT_EQ(error_pointer(doc), "/stop_reason");
  doc = good;
  doc["extra_m"] = 1;
  EXPECT_EQ(error_pointer(doc), "/extra_m");
  doc = good;
  doc["samples"][0]["t_s"] = "soon";
  EXPECT_EQ(error_pointer(doc), "/samples/0/t_s");
}

}  // namespace
}  // namespace sievebench::jobs
