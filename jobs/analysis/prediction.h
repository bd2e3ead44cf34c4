// Response surfaces over a sweep (`sievebench predict`, `chart response`, `chart predict`): a
// surrogate of every parameter of one process model over the swept axes, fitted to the per-run
// fitted parameters, and the residual curves R(t) it predicts at an untested operating point.
//
// Data. Every done run of the sweep with a usable fit (ok, at_bound, ambiguous) of the model. Runs
// with equal axis values are replicates of one design point. Parameters are modelled in the model's
// internal parameterisation q (fitting::ModelInfo::to_internal: log rates and time scales, logistic
// fractions, built-in orderings), so positive parameters are modelled in log space and every sampled
// parameter set is admissible. Axes are scaled to [0, 1]: a design's min/max (log axes in log space,
// jobs/documents/design.h), else the range of the swept values (linear).
//
// Noise (heteroscedastic nugget). Per point i with n_i seeds and per component q_a: the seed mean
// ȳ_ia is the surrogate's datum; its noise variance is σ²_ia / n_i with σ²_ia the replicate variance
// shrunk towards the pooled within-point variance s̄²_a (ν_0 = kNoisePriorDof prior degrees of freedom:
// a variance from two seeds has one degree of freedom and is unreliable on its own):
//   σ²_ia = ((n_i − 1) s²_ia + ν_0 s̄²_a) / (n_i − 1 + ν_0)      (a single seed gets s̄²_a)
// The run-to-run scatter of q at a new point is the pooled within-point covariance matrix Σ_w.
//
// Surrogates (fitting/surrogate/): Gaussian process (Matérn 5/2 or squared exponential, hyperparameters
// by maximum marginal likelihood, extra nugget g² estimated) and the weighted quadratic response
// surface. One kind serves all parameters of the model: the one with the lowest leave-one-point-out
// curve error
//   cv_rmse = sqrt(mean over points i, curves c, times t of (R_c(t; q_−i) − R_c(t; ȳ_i))²)      [-]
// (q_−i the closed-form leave-one-out predictions of the components at point i), i.e. how far the
// surface's curve at a point it has not seen lies from the fitted model's curve at that point's mean
// parameters.
//
// Prediction at x*. Per component the predictive mean μ_a and latent variance v_a; kNSamples parameter
// sets q = μ + √v ∘ z₁ + chol(Σ_w + diag g²) z₂ (z standard normal, seeded) give R_c(t) per sample;
//   remaining_fraction = R_c(t; μ)   (the curve at the predicted parameters)
//   lower, upper       = 2.5 % and 97.5 % sample quantiles: a 95 % band for the curve of ONE new DEM
//                        run at x* (surface uncertainty + replicate scatter)
//   parameters         mean = to_user(μ) (for log parameters the median), sd = standard deviation of
//                        to_user(μ + √v ∘ z₁): the uncertainty of the predicted parameter itself.
// Curves: single-curve models one per fitted scope (each passing class, the whole undersize); joint
// models (gaudin_trials) each passing class from the joint parameters and the whole undersize as the
// mass-weighted mixture Σ W0_c R_c / Σ W0_c.
// Extrapolation: x* (scaled) outside the convex hull of the design points (d = 1: their range; d ≥ 2:
// linear-programming feasibility of x* = Σ λ_i x_i, λ ≥ 0, Σ λ_i = 1).
//
// Validation (leave one point out): for every point i the surfaces are refitted without i (all its
// seeds; hyperparameters and kind chosen again) and the prediction at x_i compared with the DEM runs
// of i on the sample times t > 0:
//   max_abs_delta_r = max_{c,t} |R_c(t) − R̄_c(t)|, rms_delta_r = RMS of the same (R̄ = seed mean);
//   inside_band_fraction = share of the single-run samples R_{c,s}(t) inside [lower, upper];
//   noise_floor = max_{c,t} σ̂_c(t), σ̂² = mean_s d_s(t)² (n − 1)/n, d_s = R_s − mean_{j≠s} R_j: the
//   scatter of one run about the mean of the others rescaled to one run's standard deviation (NaN with
//   one seed). A prediction error near noise_floor is as good as one more DEM run.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fitting/curve.h"
#include "jobs/documents/design.h"

namespace sievebench::jobs {

inline constexpr double kNoisePriorDof = 2.0;
inline constexpr int kNSamples = 500;
inline constexpr int kMinDesignPoints = 3;

struct PredictionAxis {
  std::string path;   // JSON Pointer
  DesignRange range;  // scaling to [0, 1]
};

// One DEM curve of a run (remaining fraction, passing classes and the whole undersize).
struct ScopeCurve {
  int scope = -1;  // class index, or -1 = whole undersize
  std::vector<double> t_s, remaining_fraction;
};

struct PredictionRun {
  std::int64_t job_id = 0;
  std::uint64_t seed = 0;
  std::vector<double> x;  // axis values, PredictionData::axes order
  std::vector<std::pair<int, std::vector<double>>> params;  // scope -> user parameters of a usable fit
  std::vector<ScopeCurve> curves;
};

// A curve the model predicts: a passing class or the whole undersize.
struct ScopeInfo {
  int scope = -1;
  std::string label;          // class name, or "undersize"
  double diameter_m = fitting::kNaN;
  double initial_mass_kg = 0.0;  // mean over runs (weights of the joint mixture)
};

struct PredictionData {
  std::string sweep_name;
  std::string model;
  std::vector<PredictionAxis> axes;
  std::vector<PredictionRun> runs;
  std::vector<ScopeInfo> scopes;  // classes in index order, then the undersize
  std::vector<double> t_s;        // output times (a run's sample times)
  std::optional<fitting::DeckGeometry> deck;
  std::vector<std::string> notes;
};

enum class SurrogateKind { gp_matern52, gp_squared_exponential, quadratic };
std::string to_string(SurrogateKind kind);  // gaussian_process_matern52, ..., quadratic

struct PredictOptions {
  int n_samples = kNSamples;
  std::uint64_t seed = 1;
  std::optional<SurrogateKind> kind;  // force one kind (default: leave-one-point-out choice)
};

struct ParameterEstimate {
  std::string name;
  double mean = fitting::kNaN, sd = fitting::kNaN;
};

struct PredictedCurve {
  int scope = -1;
  std::string label;
  std::vector<double> t_s, remaining_fraction, lower, upper;
};

struct SurrogateScore {
  SurrogateKind kind;
  double cv_rmse = fitting::kNaN;
};

struct Prediction {
  std::string model;
  std::vector<std::pair<std::string, double>> at;  // axis pointer -> value
  bool extrapolation = false;
  std::vector<std::pair<std::string, std::vector<ParameterEstimate>>> parameters;  // scope label -> params
  std::vector<PredictedCurve> curves;
  SurrogateScore surrogate;
  std::vector<SurrogateScore> candidates;  // every kind tried, with its cv_rmse
};

// A design point: axis values and, per scope, the seed mean and standard deviation of each user
// parameter (for charts).
struct DesignPoint {
  std::vector<double> x;
  int n_runs = 0;
  std::vector<std::pair<std::string, std::vector<ParameterEstimate>>> parameters;
};

class ResponseModel {
 public:
  // Fits the surrogates; `exclude_point` leaves out every run of that design point (index into
  // design_points()). std::invalid_argument with a clear reason when fewer than kMinDesignPoints
  // points have usable fits.
  static ResponseModel fit(const PredictionData& data, const PredictOptions& options = {},
                           std::optional<std::size_t> exclude_point = std::nullopt);
  ~ResponseModel();
  ResponseModel(ResponseModel&&) noexcept;
  ResponseModel& operator=(ResponseModel&&) noexcept;

  Prediction predict(const std::vector<double>& x) const;
  // Parameter estimates of one scope label ("undersize", a class name) at x; empty if no such scope.
  std::vector<ParameterEstimate> parameters(const std::string& scope_label, const std::vector<double>& x) const;
  bool inside_hull(const std::vector<double>& x) const;
  const std::vector<DesignPoint>& design_points() const;

 private:
  struct Impl;
  explicit ResponseModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The design points of the data (equal axis values grouped), in order of first appearance.
std::vector<std::vector<double>> design_point_values(const PredictionData& data);

struct ValidationPoint {
  std::vector<std::pair<std::string, double>> at;
  int n_seeds = 0;
  double max_abs_delta_r = fitting::kNaN, rms_delta_r = fitting::kNaN;
  double inside_band_fraction = fitting::kNaN, noise_floor = fitting::kNaN;
  bool extrapolation = false;  // the point lies outside the hull of the other points
  std::string kind;            // surrogate kind chosen without the point
};

struct Validation {
  std::vector<ValidationPoint> points;
  int n_points = 0;
  double median_max_abs_delta_r = fitting::kNaN, max_max_abs_delta_r = fitting::kNaN;
  double median_rms_delta_r = fitting::kNaN, median_noise_floor = fitting::kNaN;
  double median_ratio_to_noise_floor = fitting::kNaN;  // of max_abs_delta_r / noise_floor, points with a floor
  double inside_band_fraction = fitting::kNaN;          // over every DEM sample of every point
  std::vector<std::string> notes;
};

Validation validate(const PredictionData& data, const PredictOptions& options = {});

// x in [0, 1]^d (rows = points) contains p in its convex hull (tolerance 1e-9).
bool in_convex_hull(const std::vector<std::vector<double>>& points, const std::vector<double>& p);

// A measured curve (`fit-csv` layout) against a prediction: per class column whose name is a
// predicted scope (and "undersize" from mass columns when there are >= 2 classes), on the measured
// times inside the predicted time range.
struct MeasuredComparison {
  std::string scope;
  int n_samples = 0;
  double max_abs_delta_r = fitting::kNaN, inside_band_fraction = fitting::kNaN;
  std::vector<ParameterEstimate> fitted;  // the model fitted to the measured curve (fit-csv), user units
  std::string fit_status;
};
std::vector<MeasuredComparison> compare_measured(const Prediction& prediction, const std::string& model,
                                                 const std::vector<double>& t_s,
                                                 const std::vector<std::vector<double>>& remaining_by_class,
                                                 const std::vector<std::string>& class_names);

// ---- database ------------------------------------------------------------------------------------

// The prediction data of `model` over the sweep (name or id) in the database at db_path (read-only).
// std::runtime_error: no database, unknown sweep, no numeric swept axis, unknown model.
PredictionData load_prediction_data(const std::string& db_path, const std::string& sweep_name_or_id,
                                    const std::string& model);

// The model `predict` uses when none is given: the best mean rank within the best group of `rank`
// (jobs::best_group), or the best AICc mean rank where the sweep has no replicated points.
// std::runtime_error when nothing is ranked.
std::string default_prediction_model(const std::string& db_path, const std::string& sweep_name_or_id);

// Index of the axis named by its pointer or (unique) last token; std::invalid_argument otherwise.
std::size_t axis_index(const std::vector<PredictionAxis>& axes, const std::string& name);

// "--at" values: POINTER=VALUE (or LAST_TOKEN=VALUE when unique) for every axis, in axis order.
// std::invalid_argument naming the problem (unknown axis, missing axis, not a number).
std::vector<double> parse_at(const std::vector<PredictionAxis>& axes, const std::vector<std::string>& at);

}  // namespace sievebench::jobs
