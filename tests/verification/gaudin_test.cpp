// Gaudin passage probability: spheres dropped vertically at random positions over a square-aperture
// deck pass without touching with probability p = ((a - d)/(a + w))^2 (docs/screening-models.md §2, §6.1.1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "solver/insertion.h"
#include "solver/simulation.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver {
namespace {

constexpr double kD = 3.0e-3;  // sphere diameter; the aperture is varied to set d/a
constexpr int kSide = 30;      // spheres on a kSide x kSide lattice of every other cell: N = 900

// Two-sided 99 % acceptance interval [lo, hi] of Binomial(n, p): P(X < lo) <= 0.005, P(X > hi) <= 0.005.
std::pair<int, int> binomial_band(int n, double p) {
  std::vector<double> pmf(n + 1);
  for (int k = 0; k <= n; ++k)
    pmf[k] = std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
                      (n - k) * std::log1p(-p));
  int lo = 0;
  for (double c = 0.0; lo <= n && c + pmf[lo] <= 0.005; ++lo) c += pmf[lo];
  int hi = n;
  for (double c = 0.0; hi >= 0 && c + pmf[hi] <= 0.005; --hi) c += pmf[hi];
  return {lo, hi};
}

struct Drop {
  int n = 0;
  int clean = 0;              // passed with deck_contacts == 0
  int geometric_clean = 0;    // positions inside the analytic pass region
  int mismatches = 0;         // particles whose outcome differs from the analytic region
};

// One sphere per every other cell (centres >= 2 pitches apart: they never meet), uniform over its
// cell, released from rest with the lowest point 0.05 mm above the deck top; motionless deck.
Drop drop(DeckSurface surface, double a, double w) {
  Scene s = testing::base_scene();
  const double pitch = a + w;
  s.deck.length_m = s.deck.width_m = 2 * (kSide + 1) * pitch;  // + one free cell at each wall
  s.deck.surface = surface;
  s.run.simulated_time_s = 0.06;  // free fall to z_pass (<= 7.6 mm) takes <= 0.04 s
  s.run.output_interval_s = 0.01;
  std::mt19937_64 rng(12345);
  std::vector<PlacedParticle> ps;
  std::vector<bool> expect_clean;
  const double x0 = -(kSide + 1) * pitch;
  const double half_free = 0.5 * (a - kD);  // clear half-width for the centre inside one opening
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j) {
      const double u = unit_uniform(rng()), v = unit_uniform(rng());
      const double cx = x0 + (2 * i + 1.5) * pitch, cy = x0 + (2 * j + 1.5) * pitch;
      const double x = cx + (u - 0.5) * pitch, y = cy + (v - 0.5) * pitch;
      ps.push_back({static_cast<int>(ps.size()) + 1, 0, kD, x, y, 0.5 * kD + 0.05e-3});
      expect_clean.push_back(std::abs(x - cx) < half_free && std::abs(y - cy) < half_free);
    }
  testing::use_packing(s, ps);
  const RunResult r = run(s);
  EXPECT_EQ(r.stop_reason, StopReason::completed);
  Drop out;
  out.n = static_cast<int>(ps.size());
  std::vector<bool> clean(ps.size() + 1, false);
  for (const auto& e : r.passages)
    if (e.deck_contacts == 0) {
      ++out.clean;
      clean[e.particle_id] = true;
    }
  for (size_t k = 0; k < ps.size(); ++k) {
    out.geometric_clean += expect_clean[k];
    out.mismatches += expect_clean[k] != clean[ps[k].id];
  }
  return out;
}

class VerificationGaudin : public ::testing::TestWithParam<double> {};

// Plate: square holes a, bars w = 0.2 a, 1 mm thick. The sample fraction must lie in the 99 %
// binomial band of p = ((a - d)/(a + w))^2; in addition every single outcome must agree with the
// analytic pass region |x - x_c| < (a - d)/2 and |y - y_c| < (a - d)/2 (deterministic geometry;
// a sphere grazing the boundary within 1e-9 m could disagree, a null event for random positions).
TEST_P(VerificationGaudin, PunchedPlate) {
  const double a = kD / GetParam(), w = 0.2 * a;
  const Drop r = drop(PunchedPlate{a, w, HoleShape::square, 0.0}, a, w);
  const double p = std::pow((a - kD) / (a + w), 2);
  const auto [lo, hi] = binomial_band(r.n, p);
  EXPECT_GE(r.clean, lo) << "p = " << p;
  EXPECT_LE(r.clean, hi) << "p = " << p;
  EXPECT_EQ(r.mismatches, 0);
}

// Woven wire (stacked straight wires of diameter w at pitch a + w): same probability.
TEST_P(VerificationGaudin, WovenWire) {
  const double a = kD / GetParam(), w = 0.2 * a;
  const Drop r = drop(WovenWire{a, w}, a, w);
  const double p = std::pow((a - kD) / (a + w), 2);
  const auto [lo, hi] = binomial_band(r.n, p);
  EXPECT_GE(r.clean, lo) << "p = " << p;
  EXPECT_LE(r.clean, hi) << "p = " << p;
  EXPECT_EQ(r.mismatches, 0);
}

INSTANTIATE_TEST_SUITE_P(DiameterOverAperture, VerificationGaudin, ::testing::Values(0.2, 0.5, 0.8),
                         [](const auto& param_info) {
                           return "d_over_a_" + std::to_string(static_cast<int>(param_info.param * 10 + 0.5));
                         });

}  // namespace
}  // namespace sievebench::solver
