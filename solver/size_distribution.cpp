#include "solver/size_distribution.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "solver/insertion.h"
#include "solver/shape/shape_properties.h"
#include "solver/message_number.h"

namespace sievebench::solver {

namespace {

// Density of the law in its own basis at d (unnormalised).
double law_density(const SizeLaw& law, double d) {
  return std::visit(
      [d](const auto& l) -> double {
        using L = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<L, UniformSize>) {
          return 1.0;
        } else if constexpr (std::is_same_v<L, NormalSize>) {
          const double z = (d - l.mean_m) / l.sd_m;
          return std::exp(-0.5 * z * z);
        } else if constexpr (std::is_same_v<L, LogNormalSize>) {
          const double z = std::log(d / l.median_m) / l.sigma_ln;
          return std::exp(-0.5 * z * z) / d;
        } else {
          static_assert(std::is_same_v<L, SieveTableSize>);
          return 0.0;  // tabulated per interval (SizeTable)
        }
      },
      law);
}

// Number density from a density in `basis`, relative to d_ref (keeps the numbers near 1).
double to_number(double density, SizeBasis basis, double d, double d_ref) {
  if (basis == SizeBasis::number) return density;
  const double s = d_ref / d;
  return density * s * s * s;
}

}  // namespace

SizeTable::SizeTable(const SizeDistribution& dist) {
  const double d_ref = dist.max_m;
  // Cells as (left edge, right edge, number density at left, at right).
  struct Cell {
    double a, b, fa, fb;
  };
  std::vector<Cell> cells;
  if (const auto* table = std::get_if<SieveTableSize>(&dist.law)) {
    const int per = std::max(16, kTableCells / static_cast<int>(std::max<std::size_t>(1, table->fractions.size())));
    for (const SieveFraction& f : table->fractions) {
      if (!(f.mass_fraction > 0.0)) continue;
      const double q3 = f.mass_fraction / (f.upper_m - f.lower_m);  // uniform mass density
      const double ratio = std::log(f.upper_m / f.lower_m) / per;
      for (int i = 0; i < per; ++i) {
        const double a = f.lower_m * std::exp(ratio * i);
        const double b = i + 1 == per ? f.upper_m : f.lower_m * std::exp(ratio * (i + 1));
        cells.push_back({a, b, to_number(q3, SizeBasis::mass, a, d_ref), to_number(q3, SizeBasis::mass, b, d_ref)});
      }
    }
  } else {
    const double ratio = std::log(dist.max_m / dist.min_m) / kTableCells;
    for (int i = 0; i < kTableCells; ++i) {
      const double a = dist.min_m * std::exp(ratio * i);
      const double b = i + 1 == kTableCells ? dist.max_m : dist.min_m * std::exp(ratio * (i + 1));
      cells.push_back({a, b, to_number(law_density(dist.law, a), dist.basis, a, d_ref),
                       to_number(law_density(dist.law, b), dist.basis, b, d_ref)});
    }
  }
  d_.reserve(2 * cells.size());
  double n_sum = 0.0, m_sum = 0.0;
  for (const Cell& c : cells) {
    d_.push_back(c.a);
    number_.push_back(n_sum);
    mass_.push_back(m_sum);
    const double h = c.b - c.a;
    const double sa = c.a / d_ref, sb = c.b / d_ref;
    n_sum += 0.5 * h * (c.fa + c.fb);
    m_sum += 0.5 * h * (c.fa * sa * sa * sa + c.fb * sb * sb * sb);
    d_.push_back(c.b);
    number_.push_back(n_sum);
    mass_.push_back(m_sum);
  }
  for (double& v : number_) v /= n_sum;
  for (double& v : mass_) v /= m_sum;
  mean_cube_ = m_sum / n_sum * d_ref * d_ref * d_ref;
}

double SizeTable::cdf(const std::vector<double>& d, const std::vector<double>& cum, double x) {
  if (x <= d.front()) return 0.0;
  if (x >= d.back()) return 1.0;
  const auto it = std::upper_bound(d.begin(), d.end(), x);
  const std::size_t hi = static_cast<std::size_t>(it - d.begin()), lo = hi - 1;
  const double w = d[hi] > d[lo] ? (x - d[lo]) / (d[hi] - d[lo]) : 1.0;
  return cum[lo] + w * (cum[hi] - cum[lo]);
}

double SizeTable::quantile(const std::vector<double>& d, const std::vector<double>& cum, double u) {
  if (u <= 0.0) return d.front();
  if (u >= 1.0) return d.back();
  const auto it = std::upper_bound(cum.begin(), cum.end(), u);
  const std::size_t hi = static_cast<std::size_t>(it - cum.begin()), lo = hi - 1;
  const double w = cum[hi] > cum[lo] ? (u - cum[lo]) / (cum[hi] - cum[lo]) : 0.0;
  return d[lo] + w * (d[hi] - d[lo]);
}

double SizeTable::number_cdf(double d_m) const { return cdf(d_, number_, d_m); }
double SizeTable::mass_cdf(double d_m) const { return cdf(d_, mass_, d_m); }
double SizeTable::number_quantile(double u) const { return quantile(d_, number_, u); }
double SizeTable::mass_quantile(double p) const { return quantile(d_, mass_, p); }

double reference_diameter(const SizeDistribution& dist) { return SizeTable(dist).mass_quantile(0.5); }

std::uint64_t diameter_stream_seed(std::uint64_t scene_seed, int class_index) {
  std::uint64_t z = scene_seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(class_index) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::vector<double> sample_diameters(const SizeDistribution& dist, int n, std::uint64_t seed) {
  const SizeTable table(dist);
  std::mt19937_64 rng(seed);
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(std::max(0, n)));
  for (int i = 0; i < n; ++i) out.push_back(table.number_quantile(unit_uniform(rng())));
  return out;
}

std::vector<std::pair<std::string, std::string>> distribution_problems(const SizeDistribution& dist) {
  std::vector<std::pair<std::string, std::string>> out;
  if (const auto* table = std::get_if<SieveTableSize>(&dist.law)) {
    if (table->fractions.empty()) {
      out.emplace_back("/sieve_fractions", "needs at least one interval");
      return out;
    }
    double sum = 0.0;
    for (std::size_t j = 0; j < table->fractions.size(); ++j) {
      const SieveFraction& f = table->fractions[j];
      const std::string p = "/sieve_fractions/" + std::to_string(j);
      if (!(std::isfinite(f.lower_m) && f.lower_m > 0.0)) out.emplace_back(p + "/lower_m", "must be > 0, got " + message_number(f.lower_m));
      if (!(std::isfinite(f.upper_m) && f.upper_m > f.lower_m))
        out.emplace_back(p + "/upper_m", "must be > lower_m (" + message_number(f.lower_m) + "), got " + message_number(f.upper_m));
      if (j > 0 && f.lower_m != table->fractions[j - 1].upper_m)
        out.emplace_back(p + "/lower_m", "must equal the previous upper_m (" + message_number(table->fractions[j - 1].upper_m) +
                                             "): intervals are contiguous and ascending");
      if (!(std::isfinite(f.mass_fraction) && f.mass_fraction >= 0.0 && f.mass_fraction <= 1.0))
        out.emplace_back(p + "/mass_fraction", "must be in [0, 1], got " + message_number(f.mass_fraction));
      else
        sum += f.mass_fraction;
    }
    // Lab sieve analyses are reported to ~0.1 %; the fractions must add up to that.
    if (out.empty() && std::abs(sum - 1.0) > 1e-3)
      out.emplace_back("/sieve_fractions", "mass fractions sum to " + message_number(sum) + ", expected 1 (within 1e-3)");
    if (out.empty() && (dist.min_m != table->fractions.front().lower_m || dist.max_m != table->fractions.back().upper_m))
      out.emplace_back("/sieve_fractions", "bounds must be the first lower_m and the last upper_m");
    return out;
  }
  if (!(std::isfinite(dist.min_m) && dist.min_m > 0.0)) out.emplace_back("/min_m", "must be > 0, got " + message_number(dist.min_m));
  if (!(std::isfinite(dist.max_m) && dist.max_m > dist.min_m))
    out.emplace_back("/max_m", "must be > min_m (" + message_number(dist.min_m) + "), got " + message_number(dist.max_m));
  std::visit(
      [&](const auto& l) {
        using L = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<L, NormalSize>) {
          if (!std::isfinite(l.mean_m)) out.emplace_back("/mean_m", "must be finite");
          if (!(std::isfinite(l.sd_m) && l.sd_m > 0.0)) out.emplace_back("/sd_m", "must be > 0, got " + message_number(l.sd_m));
        } else if constexpr (std::is_same_v<L, LogNormalSize>) {
          if (!(std::isfinite(l.median_m) && l.median_m > 0.0))
            out.emplace_back("/median_m", "must be > 0, got " + message_number(l.median_m));
          if (!(std::isfinite(l.sigma_ln) && l.sigma_ln > 0.0))
            out.emplace_back("/sigma_ln", "must be > 0, got " + message_number(l.sigma_ln));
        }
      },
      dist.law);
  if (!out.empty()) return out;
  // The truncation window must hold the law: with a tabulated density below 1e-12 of its peak
  // everywhere in [min_m, max_m] the draw would be round-off (e.g. a normal 40 sd outside the bounds).
  double peak = 0.0;
  const double ratio = std::log(dist.max_m / dist.min_m) / kTableCells;
  for (int i = 0; i <= kTableCells; ++i) peak = std::max(peak, law_density(dist.law, dist.min_m * std::exp(ratio * i)));
  const double mode = std::visit(
      [&](const auto& l) -> double {
        using L = std::decay_t<decltype(l)>;
        if constexpr (std::is_same_v<L, NormalSize>) return law_density(dist.law, l.mean_m);
        else if constexpr (std::is_same_v<L, LogNormalSize>) return law_density(dist.law, l.median_m * std::exp(-l.sigma_ln * l.sigma_ln));
        else return 1.0;
      },
      dist.law);
  if (!(peak > 1e-12 * mode))
    out.emplace_back("/min_m", "the distribution has (numerically) no particles within [min_m, max_m] = [" +
                                   message_number(dist.min_m) + ", " + message_number(dist.max_m) + "] m");
  return out;
}

double mean_particle_mass(const SizeClass& c, double density_kg_m3) {
  const double m = particle_mass(c, density_kg_m3);
  if (!c.distribution) return m;
  const double d3 = c.diameter_m * c.diameter_m * c.diameter_m;
  return m * (SizeTable(*c.distribution).mean_cube_m3() / d3);
}

double min_diameter(const SizeClass& c) { return c.distribution ? c.distribution->min_m : c.diameter_m; }
double max_diameter(const SizeClass& c) { return c.distribution ? c.distribution->max_m : c.diameter_m; }

}  // namespace sievebench::solver
