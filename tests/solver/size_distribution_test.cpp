// Size distributions within a class: tabulated CDFs against closed forms, samples against their
// distribution (Kolmogorov-Smirnov), the engine's particles, sieve-interval residuals, problems.
#include "solver/size_distribution.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/material.h"
#include "solver/simulation.h"
#include "test_scenes.h"

namespace sievebench::solver {
namespace {

double phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

struct Case {
  const char* name;
  SizeDistribution dist;
  std::function<double(double)> cdf;  // closed-form number CDF on [min, max]
};

std::vector<Case> cases() {
  const double a = 2.0e-3, b = 4.0e-3;
  std::vector<Case> out;
  out.push_back({"uniform_number", {UniformSize{}, a, b, SizeBasis::number}, [=](double d) { return (d - a) / (b - a); }});
  // Uniform by mass: number density ~ d^-3, F(d) = (a^-2 - d^-2) / (a^-2 - b^-2).
  auto inv_cube = [=](double d) { return (1 / (a * a) - 1 / (d * d)) / (1 / (a * a) - 1 / (b * b)); };
  out.push_back({"uniform_mass", {UniformSize{}, a, b, SizeBasis::mass}, inv_cube});
  // A one-interval sieve table is the same law.
  out.push_back({"sieve_one_interval", {SieveTableSize{{{a, b, 1.0}}}, a, b, SizeBasis::mass}, inv_cube});
  const double mu = 3.1e-3, sd = 0.4e-3;
  out.push_back({"normal_number", {NormalSize{mu, sd}, a, b, SizeBasis::number}, [=](double d) {
                   return (phi((d - mu) / sd) - phi((a - mu) / sd)) / (phi((b - mu) / sd) - phi((a - mu) / sd));
                 }});
  const double med = 2.8e-3, s = 0.15;
  auto z = [=](double d) { return std::log(d / med) / s; };
  out.push_back({"lognormal_number", {LogNormalSize{med, s}, a, b, SizeBasis::number},
                 [=](double d) { return (phi(z(d)) - phi(z(a))) / (phi(z(b)) - phi(z(a))); }});
  // Log-normal by mass of sigma s is log-normal by number with median med exp(-3 s^2) (Hatch-Choate).
  const double med0 = med * std::exp(-3.0 * s * s);
  auto z0 = [=](double d) { return std::log(d / med0) / s; };
  out.push_back({"lognormal_mass", {LogNormalSize{med, s}, a, b, SizeBasis::mass},
                 [=](double d) { return (phi(z0(d)) - phi(z0(a))) / (phi(z0(b)) - phi(z0(a))); }});
  return out;
}

// Tabulation: trapezoid on 4096 log cells; its CDF error is O(h^2) ~ 1e-8 here. The header promises
// < 1e-5; checking 1e-6 keeps margin while still catching any slip in the basis conversion (which
// would be O(0.1)).
TEST(SolverSizeDistribution, TabulatedCdfMatchesClosedForms) {
  for (const Case& c : cases()) {
    ASSERT_TRUE(distribution_problems(c.dist).empty()) << c.name;
    const SizeTable t(c.dist);
    double worst = 0.0;
    for (int i = 0; i <= 1000; ++i) {
      const double d = c.dist.min_m + (c.dist.max_m - c.dist.min_m) * i / 1000.0;
      worst = std::max(worst, std::abs(t.number_cdf(d) - c.cdf(d)));
    }
    EXPECT_LT(worst, 1e-6) << c.name;
    EXPECT_EQ(t.number_cdf(c.dist.min_m * 0.5), 0.0) << c.name;
    EXPECT_EQ(t.number_cdf(c.dist.max_m * 2.0), 1.0) << c.name;
  }
}

// Kolmogorov-Smirnov: for n iid draws from F, sqrt(n) D_n tends to the Kolmogorov law K with
// P(K > 1.95) = 0.001 and P(K < 0.44) = 0.01. The band [0.44, 1.95] / sqrt(n) is two-sided: a
// sampler from the wrong law fails the upper bound; a non-random one (stratified quantiles, a
// repeated value) fails the lower. Six fixed streams: the chance that a correct sampler fails any
// is below 6 x 0.011 = 7 %, but the seeds are fixed, so the outcome is reproducible.
TEST(SolverSizeDistribution, SamplesPassKolmogorovSmirnovBand) {
  const int n = 20000;
  int k = 0;
  for (const Case& c : cases()) {
    std::vector<double> d = sample_diameters(c.dist, n, diameter_stream_seed(12345, k++));
    std::sort(d.begin(), d.end());
    double dn = 0.0;
    for (int i = 0; i < n; ++i) {
      const double f = c.cdf(d[static_cast<size_t>(i)]);
      dn = std::max({dn, std::abs(f - static_cast<double>(i) / n), std::abs(static_cast<double>(i + 1) / n - f)});
    }
    EXPECT_GT(dn * std::sqrt(n), 0.44) << c.name;
    EXPECT_LT(dn * std::sqrt(n), 1.95) << c.name;
    EXPECT_GE(d.front(), c.dist.min_m) << c.name;
    EXPECT_LE(d.back(), c.dist.max_m) << c.name;
  }
}

// A two-row sieve table: the number fraction in each row follows from the mass fractions:
// N_j ~ f_j <d^-3>_j (uniform mass density in d), so the sample's mass fractions per row must
// be the table's. 20000 draws: the mass fraction of the first row has a relative sampling SD of
// ~1 %; 5 SD = 0.05 absolute on 0.3 is the band.
TEST(SolverSizeDistribution, SieveTableSampleReproducesMassFractions) {
  const SizeDistribution dist{SieveTableSize{{{2e-3, 3e-3, 0.3}, {3e-3, 4e-3, 0.7}}}, 2e-3, 4e-3, SizeBasis::mass};
  ASSERT_TRUE(distribution_problems(dist).empty());
  const std::vector<double> d = sample_diameters(dist, 20000, 7);
  double low = 0.0, all = 0.0;
  for (const double x : d) {
    all += x * x * x;
    if (x < 3e-3) low += x * x * x;
  }
  EXPECT_NEAR(low / all, 0.3, 0.05);
  EXPECT_NEAR(SizeTable(dist).mass_cdf(3e-3), 0.3, 1e-9);
  EXPECT_NEAR(reference_diameter(dist), 3e-3 + (0.2 / 0.7) * 1e-3, 1e-8);
}

TEST(SolverSizeDistribution, ProblemsNameTheField) {
  auto first = [](const SizeDistribution& d) {
    const auto p = distribution_problems(d);
    return p.empty() ? std::string() : p.front().first;
  };
  EXPECT_EQ(first({NormalSize{3e-3, 0.0}, 2e-3, 4e-3, SizeBasis::number}), "/sd_m");
  EXPECT_EQ(first({LogNormalSize{3e-3, -1.0}, 2e-3, 4e-3, SizeBasis::number}), "/sigma_ln");
  EXPECT_EQ(first({UniformSize{}, 4e-3, 2e-3, SizeBasis::number}), "/max_m");
  EXPECT_EQ(first({UniformSize{}, -1.0, 2e-3, SizeBasis::number}), "/min_m");
  // A normal 50 sd away from its bounds has no particles there.
  EXPECT_EQ(first({NormalSize{3e-3, 1e-5}, 3.5e-3, 4e-3, SizeBasis::number}), "/min_m");
  EXPECT_EQ(first({SieveTableSize{}, 0.0, 0.0, SizeBasis::mass}), "/sieve_fractions");
  EXPECT_EQ(first({SieveTableSize{{{2e-3, 3e-3, 0.5}, {3e-3, 2.5e-3, 0.5}}}, 2e-3, 2.5e-3, SizeBasis::mass}),
            "/sieve_fractions/1/upper_m");
  EXPECT_EQ(first({SieveTableSize{{{2e-3, 3e-3, 0.5}, {3e-3, 4e-3, 1.5}}}, 2e-3, 4e-3, SizeBasis::mass}),
            "/sieve_fractions/1/mass_fraction");
}

// A polydisperse class of 2-4 mm spheres in a scene with a 5 mm plate.
Scene poly_scene(int count) {
  Scene s = testing::base_scene();
  SizeClass& c = s.particles.classes[0];
  c.distribution = SizeDistribution{UniformSize{}, 2.0e-3, 4.0e-3, SizeBasis::number};
  c.diameter_m = reference_diameter(*c.distribution);
  c.count = count;
  s.particles.packing = RandomPacking{};
  s.motion = LinearMotion{25.0, 2.0e-3, 0.7853981633974483};
  s.run.settle_time_s = 0.05;
  s.run.simulated_time_s = 0.2;
  s.run.output_interval_s = 0.01;
  return s;
}

TEST(SolverSizeDistribution, EngineParticlesCarryTheirOwnSize) {
  const Scene s = poly_scene(200);
  ASSERT_TRUE(validate(s).empty());
  const std::vector<PlacedParticle> placed = initial_particles(s);
  ASSERT_EQ(placed.size(), 200u);
  // Deterministic from the seed, and the packing order is largest first.
  const std::vector<PlacedParticle> again = initial_particles(s);
  for (size_t i = 0; i < placed.size(); ++i) {
    EXPECT_EQ(placed[i].diameter_m, again[i].diameter_m);
    EXPECT_EQ(placed[i].x_m, again[i].x_m);
    if (i > 0) {
      EXPECT_LE(placed[i].diameter_m, placed[i - 1].diameter_m);
    }
  }
  const Engine e(s, placed);
  double d_min = 1.0;
  for (int i = 0; i < e.state().size(); ++i) {
    const double d = 2.0 * e.state().radius[i];
    d_min = std::min(d_min, d);
    EXPECT_GE(d, 2.0e-3);
    EXPECT_LE(d, 4.0e-3);
    EXPECT_DOUBLE_EQ(e.state().mass[i], sphere_mass(d, s.particles.density_kg_m3));
  }
  EXPECT_LT(d_min, 2.1e-3);  // 200 uniform draws on [2, 4] mm: P(min > 2.1 mm) = 0.95^200 ~ 4e-5
  // Skin and time step follow the smallest particle (min_m), not the reference size.
  EXPECT_DOUBLE_EQ(default_skin(s), 0.25 * 2.0e-3);
  Scene mono = s;
  mono.particles.classes[0].distribution.reset();
  const double tc_poly = derive_material(s).min_contact_time_s, tc_mono = derive_material(mono).min_contact_time_s;
  // Undamped t_c ~ sqrt(m): the 2 mm particle against the ~3 mm reference; damping changes it by < 10 %.
  const double ratio = std::pow(2.0e-3 / s.particles.classes[0].diameter_m, 1.5);
  EXPECT_NEAR(tc_poly / tc_mono, ratio, 0.1 * ratio);
}

// Residuals per sieve interval add up to the class residual at every sample (counts exactly; masses
// to round-off of a few hundred terms, 1e-12 relative).
TEST(SolverSizeDistribution, SieveIntervalResidualsAddUpToTheClass) {
  Scene s = poly_scene(150);
  s.output.sieve_intervals_m = {2.0e-3, 2.5e-3, 3.0e-3, 3.5e-3, 4.0e-3 + 1e-9};
  ASSERT_TRUE(validate(s).empty());
  const RunResult r = run(s);
  ASSERT_EQ(r.stop_reason, StopReason::completed);
  ASSERT_EQ(r.intervals.size(), 4u);
  int initial = 0;
  for (const IntervalSummary& iv : r.intervals) initial += iv.initial_count;
  EXPECT_EQ(initial, r.classes[0].initial_count);
  bool passed_some = false;
  for (const ResidualSample& sm : r.samples) {
    ASSERT_EQ(sm.interval_count.size(), 4u);
    EXPECT_EQ(std::accumulate(sm.interval_count.begin(), sm.interval_count.end(), 0), sm.count[0]);
    const double m = std::accumulate(sm.interval_mass_kg.begin(), sm.interval_mass_kg.end(), 0.0);
    EXPECT_NEAR(m, sm.mass_kg[0], 1e-12 * r.classes[0].initial_mass_kg);
    passed_some = passed_some || sm.count[0] < r.classes[0].initial_count;
  }
  EXPECT_TRUE(passed_some);  // 2-4 mm spheres through 5 mm holes: the curves are not flat
  // Finer particles pass first: the smallest interval has lost a larger share than the largest.
  const ResidualSample& last = r.samples.back();
  const double f_small = last.interval_mass_kg[0] / r.intervals[0].initial_mass_kg;
  const double f_large = last.interval_mass_kg[3] / r.intervals[3].initial_mass_kg;
  EXPECT_LT(f_small, f_large);
}

TEST(SolverSizeDistribution, ValidateNamesDistributionAndIntervalPointers) {
  Scene s = poly_scene(10);
  s.particles.classes[0].distribution->law = NormalSize{3e-3, -1.0};
  auto pointers = [](const Scene& sc) {
    std::string out;
    for (const Problem& p : validate(sc)) out += p.pointer + ";";
    return out;
  };
  EXPECT_EQ(pointers(s), "/particles/classes/0/diameter/sd_m;");
  s = poly_scene(10);
  s.output.sieve_intervals_m = {2.5e-3, 5e-3};
  EXPECT_EQ(pointers(s), "/output/sieve_intervals_m;");
  s.output.sieve_intervals_m = {1e-3};
  EXPECT_EQ(pointers(s), "/output/sieve_intervals_m;");
  // Imported particles must lie inside the class bounds.
  s = poly_scene(1);
  s.particles.packing = testing::packing_of({{1, 0, 4.5e-3, 0.0, 0.0, 0.01}});
  EXPECT_EQ(pointers(s), "/particles/packing/particles/0/diameter_m;");
}

}  // namespace
}  // namespace sievebench::solver
