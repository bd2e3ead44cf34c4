// Designs of experiments for sweeps: "mode": "lhs" (Latin hypercube) and "mode": "sobol" (Sobol'
// low-discrepancy points, scrambled by a random digital shift).
//
// Sweep document in a design mode (jobs/documents/sweep_spec.h for the other keys):
//   { "mode": "lhs" | "sobol",
//     "samples": 12,                               REQUIRED: number of design points, 1 ... 100000
//     "design_seed": 1,                            optional (default 1): the same seed gives the same points
//     "axes": [ {"path": "/motion/frequency_hz",   at least one axis; sobol: at most kMaxSobolDimensions
//                "min": 15, "max": 35,             REQUIRED, min < max
//                "scale": "linear" | "log",        optional, default linear; log: min > 0, points uniform in ln v
//                "integer": true}, ... ],          optional, default false: values rounded to integers
//     "seeds" / "replicates": as for grid (every design point gets every seed) }
// values/linspace/logspace/range are not allowed on an axis of a design; samples/design_seed only
// with a design mode. The points are expanded like a zip sweep (point i = the i-th value of every
// axis), so resubmitting the same document adds nothing (same points, same case keys).
//
// Unit-cube point u ∈ [0, 1)^d -> axis value: linear v = min + u (max − min); log v = min (max/min)^u;
// integer axes map u onto [ceil(min) − ½, floor(max) + ½) (log: onto the log range) and round, so each
// integer is equally likely.
//
// Latin hypercube (McKay, Beckman & Conover 1979): per axis a random permutation π of the n strata
// and one uniform draw inside each, u_ia = (π_a(i) + U_ia) / n; maximin variant: of kLhsCandidates
// such designs the one with the largest minimum pairwise distance (for n ≤ kMaxMaximinPoints).
// Sobol': direction numbers of Joe & Kuo (2008, new-joe-kuo-6.21201, dimensions 1-8), Gray-code
// order, 32 bits, point 0 included; each dimension XORed with a random 32-bit shift (a digital shift
// keeps the (t, m, s)-net structure of the first 2^m points).
// Random numbers: SplitMix64 from design_seed (portable: the same points on every platform).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/io/json_reader.h"

namespace sievebench::jobs {

enum class DesignKind { lhs, sobol };

inline constexpr std::size_t kMaxSobolDimensions = 8;
inline constexpr int kLhsCandidates = 20;
inline constexpr std::size_t kMaxMaximinPoints = 2000;
inline constexpr std::int64_t kMaxDesignSamples = 100'000;

// "lhs" / "sobol" -> kind; nullopt for every other text.
std::optional<DesignKind> design_kind(std::string_view mode);
// The design kind of a sweep document whose "mode" is a design mode (no problems reported here).
std::optional<DesignKind> design_kind_of(const nlohmann::json& document);

struct DesignRange {
  double min = 0.0, max = 1.0;
  bool log = false;
  bool integer = false;
};

// Axis value of a unit-cube coordinate, and back (the inverse ignores integer rounding).
double design_value(const DesignRange& range, double u);
double design_unit(const DesignRange& range, double value);

// n points in [0, 1)^d (points[i][a]).
std::vector<std::vector<double>> latin_hypercube(std::size_t n, std::size_t d, std::uint64_t seed);
// std::invalid_argument for d > kMaxSobolDimensions.
std::vector<std::vector<double>> sobol_points(std::size_t n, std::size_t d, std::uint64_t seed);
// The unshifted Sobol' points (for tests against published values).
std::vector<std::vector<double>> sobol_points_unscrambled(std::size_t n, std::size_t d);

// Centred L2 discrepancy squared (Hickernell 1998), closed form:
//   CD² = (13/12)^d − (2/n) Σ_i Π_a (1 + ½|z_ia| − ½ z_ia²) + (1/n²) Σ_ij Π_a (1 + ½|z_ia| + ½|z_ja| − ½|x_ia − x_ja|),
// z = x − ½. Smaller is more uniform.
double centred_l2_discrepancy_squared(const std::vector<std::vector<double>>& points);

// ---- reading a design sweep document (used by jobs/documents/sweep_spec.cpp) ----------------------------------

// Reads min/max/scale/integer of one axis object; reports values/linspace/logspace/range as not
// allowed in a design. nullopt when the range has problems.
std::optional<DesignRange> read_design_range(Obj& axis);

// Reads /samples and /design_seed and generates the values of every axis (values[a][i] for point i;
// integers as JSON integers). `ranges[a]` nullopt (an axis with problems) gives no values. Problems
// (pointer /samples, /axes) go into the reader.
std::vector<std::vector<nlohmann::json>> design_axis_values(Obj& root, DesignKind kind,
                                                            const std::vector<std::optional<DesignRange>>& ranges);

// The ranges of a stored, already validated design document in axis order (empty when it is not a
// design); for scaling the axes to [0, 1] in `predict`.
std::vector<DesignRange> design_ranges_of(const nlohmann::json& document);

}  // namespace sievebench::jobs
