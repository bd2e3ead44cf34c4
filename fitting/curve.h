#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fitting/fit_status.h"

namespace sievebench::fitting {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One residual curve: the amount of one undersize class (or of the whole undersize) still on the deck.
// `remaining` may be a mass (kg) or a fraction: fits use R = remaining / W0 with W0 = `initial` if set,
// else remaining at the first sample. Models assume R(0) = 1 at t = 0; sample from the start of vibration.
struct Curve {
  std::vector<double> t_s;               // sample times, s (sorted and de-duplicated by the fit)
  std::vector<double> remaining;         // amount still on the deck at t_s (kg, or fraction)
  double initial = kNaN;                 // W0 in the unit of `remaining`; NaN = remaining at the first sample
  std::vector<double> remaining_count;   // optional: particles still on the deck (needed for Poisson fits)
  double diameter_m = kNaN;              // representative class diameter (geometry models: gaudin_trials)
  std::string label;                     // names the curve in messages, e.g. "class 2", "undersize"
  // Optional measurement uncertainty: 1-sigma of each `remaining` sample, in the unit of `remaining`
  // (finite, > 0). Empty = unit weights. With it, least squares minimises chi^2 = sum ((R_model - R)/sigma_R)^2,
  // sigma_R = sigma / W0 (W0 taken as exact). residual_ols only.
  std::vector<double> sigma;
};

// Square-mesh deck geometry for probabilistic models (docs/screening-models.md §2).
struct DeckGeometry {
  double aperture_m = kNaN;    // clear aperture width a
  double wire_width_m = kNaN;  // wire/bar width w (0 for a plate with square holes and no web term)
};

// What a model is fitted to: one or more curves (+ geometry). Single-curve models are applied to every
// curve separately (one FitResult per curve); joint models (gaudin_trials) fit all curves at once.
struct FitTarget {
  std::vector<Curve> curves;
  std::optional<DeckGeometry> deck;
};

// Curve from sampled times and remaining amounts (mass or fraction). Never throws: bad values are
// reported by the fit as bad_input.
Curve curve_from_remaining(std::vector<double> t_s, std::vector<double> remaining, std::string label = {});

// True when `remaining` looks like a fraction (first sample 1 within 1e-9, nothing above 1 + 1e-9);
// informational only: fits normalise by the first sample either way.
bool looks_like_fraction(const std::vector<double>& remaining);

// Whole-undersize curve from class curves by mass: W(t) = sum_i W_i(t), W0 = sum_i W0_i, counts summed
// when every class has them, sigma = sqrt(sum_i sigma_i^2) (independent errors) when every class has one. All classes must share the sample times (throws std::invalid_argument
// naming the offending class otherwise, or when a class has no usable W0).
Curve combine_by_mass(const std::vector<Curve>& classes, std::string label = "undersize");

// Cleaned, normalised curve as the fit sees it.
struct PreparedCurve {
  std::vector<double> t_s;
  std::vector<double> r;       // R = W/W0 (or count/N0 for Poisson fits)
  std::vector<double> count;   // remaining counts (empty unless Poisson)
  std::vector<double> sigma_r; // 1-sigma of r (Curve::sigma / W0); empty = unit weights
  double n0 = kNaN;            // count at t = 0 (Poisson)
  double diameter_m = kNaN;
  std::string label;
};

struct CurveCheck {
  FitStatus status = FitStatus::ok;
  std::string message;
};

// Validation and degenerate detectors (docs/fitting.md §5.1), run before Ceres sees anything: sorts by t,
// averages duplicate times (inverse-variance weighted with sigma: the merged point has
// sigma = (sum sigma_i^-2)^-1/2, so chi^2 changes by a parameter-free constant only), normalises, then checks in order: lengths/finiteness/signs/W0 (bad_input),
// N < min_points (too_few_points), instant_passage, non_monotone, no_passage. `need_counts` demands
// a usable remaining_count (Poisson increment fits). On success `out` holds the prepared curve.
CurveCheck prepare_curve(const Curve& in, std::size_t min_points, bool need_counts, PreparedCurve& out);

// Robust noise scale of R from successive differences: 1.4826 MAD(dR)/sqrt(2) (docs/fitting.md §5.1).
double noise_sigma(const std::vector<double>& r);

// First time R <= 1 - x by linear interpolation (x = 0.5 gives t50); NaN when never reached.
double observed_passage_time(const std::vector<double>& t_s, const std::vector<double>& r, double x);

}  // namespace sievebench::fitting
