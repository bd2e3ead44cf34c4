#include "jobs/documents/design.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sievebench::jobs {
namespace {

using nlohmann::json;

// SplitMix64 (Steele, Lea & Flood 2014): a tiny portable generator; the standard library's
// distributions are implementation-defined, so the draws are built here from raw 64-bit words.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  // Uniform integer in [0, n) by rejection (no modulo bias).
  std::size_t below(std::size_t n) {
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
    std::uint64_t x;
    do x = next();
    while (x >= limit);
    return static_cast<std::size_t>(x % n);
  }
};

// Joe & Kuo (2008), new-joe-kuo-6.21201: dimension d = 2..8 as (s, a, m_1..m_s).
struct SobolRow {
  int s;
  unsigned a;
  std::array<std::uint32_t, 5> m;
};
constexpr SobolRow kJoeKuo[] = {
    {1, 0, {1}},           {2, 1, {1, 3}},          {3, 1, {1, 3, 1}},        {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},  {4, 4, {1, 3, 5, 13}},   {5, 2, {1, 1, 5, 5, 17}},
};
static_assert(std::size(kJoeKuo) + 1 == kMaxSobolDimensions);

constexpr int kBits = 32;

// Direction numbers V[k] (k = 0..31, left-aligned in 32 bits) of dimension `dim` (0-based).
std::array<std::uint32_t, kBits> directions(std::size_t dim) {
  std::array<std::uint32_t, kBits> v{};
  if (dim == 0) {
    for (int k = 0; k < kBits; ++k) v[static_cast<std::size_t>(k)] = 1u << (kBits - 1 - k);
    return v;
  }
  const SobolRow& row = kJoeKuo[dim - 1];
  const int s = row.s;
  for (int k = 0; k < std::min(s, kBits); ++k) v[static_cast<std::size_t>(k)] = row.m[static_cast<std::size_t>(k)] << (kBits - 1 - k);
  for (int k = s; k < kBits; ++k) {
    std::uint32_t x = v[static_cast<std::size_t>(k - s)] ^ (v[static_cast<std::size_t>(k - s)] >> s);
    for (int j = 1; j < s; ++j) {
      if ((row.a >> (s - 1 - j)) & 1u) x ^= v[static_cast<std::size_t>(k - j)];
    }
    v[static_cast<std::size_t>(k)] = x;
  }
  return v;
}

std::vector<std::vector<std::uint32_t>> sobol_integers(std::size_t n, std::size_t d) {
  if (d > kMaxSobolDimensions) {
    throw std::invalid_argument("sobol: at most " + std::to_string(kMaxSobolDimensions) + " dimensions");
  }
  std::vector<std::array<std::uint32_t, kBits>> v;
  for (std::size_t a = 0; a < d; ++a) v.push_back(directions(a));
  std::vector<std::vector<std::uint32_t>> out(n, std::vector<std::uint32_t>(d, 0u));
  for (std::size_t i = 1; i < n; ++i) {
    // Gray-code order: point i = point i-1 XOR V[c], c = index of the lowest zero bit of i - 1.
    std::size_t c = 0;
    for (std::size_t x = i - 1; x & 1u; x >>= 1) ++c;
    for (std::size_t a = 0; a < d; ++a) out[i][a] = out[i - 1][a] ^ v[a][c];
  }
  return out;
}

double min_pairwise_distance_squared(const std::vector<std::vector<double>>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      double s = 0.0;
      for (std::size_t a = 0; a < p[i].size(); ++a) s += (p[i][a] - p[j][a]) * (p[i][a] - p[j][a]);
      best = std::min(best, s);
    }
  }
  return best;
}

std::vector<std::vector<double>> one_latin_hypercube(std::size_t n, std::size_t d, SplitMix64& rng) {
  std::vector<std::vector<double>> p(n, std::vector<double>(d));
  std::vector<std::size_t> perm(n);
  for (std::size_t a = 0; a < d; ++a) {
    for (std::size_t i = 0; i < n; ++i) perm[i] = i;
    for (std::size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[rng.below(i)]);  // Fisher-Yates
    for (std::size_t i = 0; i < n; ++i) {
      p[i][a] = (static_cast<double>(perm[i]) + rng.uniform()) / static_cast<double>(n);
    }
  }
  return p;
}

// Derived stream per purpose, so that LHS and Sobol' of one seed do not share draws.
SplitMix64 rng_for(std::uint64_t seed, std::uint64_t purpose) {
  SplitMix64 mix{seed ^ (purpose * 0xD1B54A32D192ED03ULL)};
  mix.next();
  return mix;
}

}  // namespace

std::optional<DesignKind> design_kind(std::string_view mode) {
  if (mode == "lhs") return DesignKind::lhs;
  if (mode == "sobol") return DesignKind::sobol;
  return std::nullopt;
}

std::optional<DesignKind> design_kind_of(const nlohmann::json& document) {
  if (!document.is_object()) return std::nullopt;
  const auto it = document.find("mode");
  if (it == document.end() || !it->is_string()) return std::nullopt;
  return design_kind(it->get<std::string>());
}

double design_value(const DesignRange& r, double u) {
  if (r.integer) {
    const double lo = std::ceil(r.min), hi = std::floor(r.max);
    double v;
    if (r.log) {
      v = std::round(std::exp(std::log(r.min) + u * (std::log(r.max) - std::log(r.min))));
    } else {
      v = std::round((lo - 0.5) + u * (hi - lo + 1.0));
    }
    return std::clamp(v, lo, hi);
  }
  if (r.log) return std::exp(std::log(r.min) + u * (std::log(r.max) - std::log(r.min)));
  return r.min + u * (r.max - r.min);
}

double design_unit(const DesignRange& r, double value) {
  if (r.log) return (std::log(value) - std::log(r.min)) / (std::log(r.max) - std::log(r.min));
  return (value - r.min) / (r.max - r.min);
}

std::vector<std::vector<double>> latin_hypercube(std::size_t n, std::size_t d, std::uint64_t seed) {
  SplitMix64 rng = rng_for(seed, 1);
  std::vector<std::vector<double>> best = one_latin_hypercube(n, d, rng);
  if (n < 2 || n > kMaxMaximinPoints) return best;
  double best_distance = min_pairwise_distance_squared(best);
  for (int c = 1; c < kLhsCandidates; ++c) {
    std::vector<std::vector<double>> p = one_latin_hypercube(n, d, rng);
    const double dist = min_pairwise_distance_squared(p);
    if (dist > best_distance) best_distance = dist, best = std::move(p);
  }
  return best;
}

std::vector<std::vector<double>> sobol_points_unscrambled(std::size_t n, std::size_t d) {
  const auto ints = sobol_integers(n, d);
  std::vector<std::vector<double>> out(n, std::vector<double>(d));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t a = 0; a < d; ++a) out[i][a] = static_cast<double>(ints[i][a]) * 0x1.0p-32;
  }
  return out;
}

std::vector<std::vector<double>> sobol_points(std::size_t n, std::size_t d, std::uint64_t seed) {
  const auto ints = sobol_integers(n, d);
  SplitMix64 rng = rng_for(seed, 2);
  std::vector<std::uint32_t> shift(d);
  for (auto& s : shift) s = static_cast<std::uint32_t>(rng.next() >> 32);
  std::vector<std::vector<double>> out(n, std::vector<double>(d));
  for (std::size_t i = 0; i < n; ++i) {
    // + ½ ulp of the 32-bit grid: the centre of the point's finest cell, never exactly 0.
    for (std::size_t a = 0; a < d; ++a) out[i][a] = (static_cast<double>(ints[i][a] ^ shift[a]) + 0.5) * 0x1.0p-32;
  }
  return out;
}

double centred_l2_discrepancy_squared(const std::vector<std::vector<double>>& x) {
  const std::size_t n = x.size();
  if (n == 0) throw std::invalid_argument("discrepancy of an empty point set");
  const std::size_t d = x.front().size();
  double s1 = 0.0, s2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double p = 1.0;
    for (std::size_t a = 0; a < d; ++a) {
      const double z = std::fabs(x[i][a] - 0.5);
      p *= 1.0 + 0.5 * z - 0.5 * z * z;
    }
    s1 += p;
    for (std::size_t j = 0; j < n; ++j) {
      double q = 1.0;
      for (std::size_t a = 0; a < d; ++a) {
        q *= 1.0 + 0.5 * std::fabs(x[i][a] - 0.5) + 0.5 * std::fabs(x[j][a] - 0.5) - 0.5 * std::fabs(x[i][a] - x[j][a]);
      }
      s2 += q;
    }
  }
  const double nn = static_cast<double>(n);
  return std::pow(13.0 / 12.0, static_cast<double>(d)) - 2.0 / nn * s1 + s2 / (nn * nn);
}

std::optional<DesignRange> read_design_range(Obj& o) {
  for (const char* key : {"values", "linspace", "logspace", "range"}) {
    if (o.has(key)) o.reader().add(o.at(key), "not allowed in a design (mode lhs or sobol): give min and max");
  }
  const std::optional<double> min = o.number("min", kAnyFinite, true);
  const std::optional<double> max = o.number("max", kAnyFinite, true);
  DesignRange r;
  if (auto scale = o.string("scale")) {
    if (*scale == "log") {
      r.log = true;
    } else if (*scale != "linear") {
      o.reader().add(o.at("scale"), "unknown scale \"" + *scale + "\"; expected linear or log");
      return std::nullopt;
    }
  }
  r.integer = o.boolean_or("integer", false);
  if (!min || !max) return std::nullopt;
  r.min = *min, r.max = *max;
  if (!(r.max > r.min)) {
    o.reader().add(o.at("max"), "must be greater than min (" + number_text(r.min) + ")");
    return std::nullopt;
  }
  if (r.log && !(r.min > 0.0)) {
    o.reader().add(o.at("min"), "must be > 0 with scale log, got " + number_text(r.min));
    return std::nullopt;
  }
  if (r.integer && std::floor(r.max) - std::ceil(r.min) < 1.0) {
    o.reader().add(o.pointer(), "integer axis: [min, max] holds fewer than 2 integers");
    return std::nullopt;
  }
  return r;
}

std::vector<std::vector<nlohmann::json>> design_axis_values(Obj& root, DesignKind kind,
                                                            const std::vector<std::optional<DesignRange>>& ranges) {
  Reader& r = root.reader();
  const std::optional<std::int64_t> samples = root.integer("samples", 1, kMaxDesignSamples, true);
  const std::int64_t seed = root.integer("design_seed", 0, std::int64_t{1} << 53).value_or(1);
  std::vector<std::vector<json>> values(ranges.size());
  if (ranges.empty()) {
    r.add("/axes", "a design needs at least one axis with min and max");
    return values;
  }
  if (kind == DesignKind::sobol && ranges.size() > kMaxSobolDimensions) {
    r.add("/axes", "mode sobol supports at most " + std::to_string(kMaxSobolDimensions) + " axes, got " +
                       std::to_string(ranges.size()) + " (use lhs)");
    return values;
  }
  if (!samples) return values;
  const std::size_t n = static_cast<std::size_t>(*samples), d = ranges.size();
  const auto unit = kind == DesignKind::lhs ? latin_hypercube(n, d, static_cast<std::uint64_t>(seed))
                                            : sobol_points(n, d, static_cast<std::uint64_t>(seed));
  for (std::size_t a = 0; a < d; ++a) {
    if (!ranges[a]) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = design_value(*ranges[a], unit[i][a]);
      values[a].push_back(ranges[a]->integer ? json(static_cast<std::int64_t>(v)) : json(v));
    }
  }
  return values;
}

std::vector<DesignRange> design_ranges_of(const nlohmann::json& document) {
  std::vector<DesignRange> out;
  if (!design_kind_of(document) || !document.contains("axes") || !document["axes"].is_array()) return out;
  Reader ignored;
  for (std::size_t i = 0; i < document["axes"].size(); ++i) {
    Obj o(ignored, &document["axes"][i], "/axes/" + std::to_string(i));
    out.push_back(read_design_range(o).value_or(DesignRange{}));
  }
  return out;
}

}  // namespace sievebench::jobs
