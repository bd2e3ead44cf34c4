// Size distributions within a class (solver/scene.h SizeDistribution): number density, sampling,
// reference diameter, problems.
//
// Contract: every law is turned into its NUMBER density n(d) on [min_m, max_m] (mass basis:
// n(d) ~ q3(d) / d^3, as particle mass ~ d^3 at fixed shape and density), tabulated on
// kTableCells cells (log-spaced for continuous laws, per sieve interval for tables) and integrated by
// the trapezoidal rule; the number CDF is linear in d inside a cell. The tabulation error of the CDF
// is below 1e-5 for the laws validate() accepts (tests/solver/size_distribution_test.cpp compares
// it with the closed forms), far below any sampling band (1.36 / sqrt(N) at 95 %).
// Sampling is inverse-CDF of independent uniforms (insertion.h: one stream per class from the
// scene seed), so a distributed class is a random sample of its distribution, as a real charge is.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "solver/scene.h"

namespace sievebench::solver {

inline constexpr int kTableCells = 4096;

class SizeTable {
 public:
  // `dist` must have no distribution_problems().
  explicit SizeTable(const SizeDistribution& dist);

  // Fraction of particles (by number) with diameter <= d; 0 below min_m, 1 above max_m.
  double number_cdf(double d_m) const;
  // Fraction of the mass in particles with diameter <= d.
  double mass_cdf(double d_m) const;
  // Diameter below which a fraction u in [0, 1] of the particles lie (number basis).
  double number_quantile(double u) const;
  // Diameter below which a fraction p in [0, 1] of the mass lies (p = 0.5: x50,3).
  double mass_quantile(double p) const;
  // Number mean of d^3 [m^3]: a particle of the class has on average mass m(D) <d^3> / D^3.
  double mean_cube_m3() const { return mean_cube_; }

 private:
  static double quantile(const std::vector<double>& d, const std::vector<double>& cum, double u);
  static double cdf(const std::vector<double>& d, const std::vector<double>& cum, double x);
  std::vector<double> d_;          // cell edges (ascending; a sieve edge appears twice)
  std::vector<double> number_;     // cumulative number fraction at d_
  std::vector<double> mass_;       // cumulative mass fraction at d_
  double mean_cube_ = 0.0;
};

// The reference (class) diameter of a distribution: its mass-median diameter x50,3.
double reference_diameter(const SizeDistribution& dist);

// `n` diameters drawn independently from the number distribution with the stream `seed`
// (deterministic; the order is the draw order).
std::vector<double> sample_diameters(const SizeDistribution& dist, int n, std::uint64_t seed);

// Seed of class k's diameter stream from the scene seed (SplitMix64 finaliser of seed and k, so the
// stream is independent of the packing stream, which uses the scene seed itself).
std::uint64_t diameter_stream_seed(std::uint64_t scene_seed, int class_index);

// Problems of a distribution: pairs (field relative to the class's "diameter" object, e.g.
// "/sd_m" or "/sieve_fractions/2/upper_m", message). Empty means usable.
std::vector<std::pair<std::string, std::string>> distribution_problems(const SizeDistribution& dist);

// Number-mean mass of one particle of the class [kg]: particle_mass(c) (at diameter_m), times
// <d^3> / diameter_m^3 for a polydisperse class. Class counts from mass fractions divide by it.
double mean_particle_mass(const SizeClass& c, double density_kg_m3);

// Smallest and largest particle diameter of a class (distribution bounds, or diameter_m).
double min_diameter(const SizeClass& c);
double max_diameter(const SizeClass& c);

}  // namespace sievebench::solver
