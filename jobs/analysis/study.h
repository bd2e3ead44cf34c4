// Speed-versus-accuracy studies: a study is an ordinary sweep whose axes are numerical
// settings (dt/t_c, integrator, collision time, clump resolution, neighbour skin, ...) with replicate
// seeds. Every setting (one value per axis; the seeds of a setting are its replicates) is measured
// against a reference setting by its residual curves and by its cost.
//
// Notation: s a setting, i a done run (seed) of s, c a size class (matched by class index), R_{s,i,c}(t)
// the stored residual mass fraction (dimensionless, 1 at t = 0).
//
// Seed mean. R̄_{s,c}(t) = (1/n) Σ_i R_{s,i,c}(t) on the sample times of the first done run of s that
// has class c (job order); a run whose times differ is interpolated linearly onto those times, and times
// outside any run's [t_first, t_last] are dropped (the mean lives on the overlap of all its seeds). Runs
// of one sweep normally share output_interval_s, so this is a plain average at common times.
//
// Accuracy against the reference setting ref, over the classes present in both and the reference's
// sample times t_k inside the overlap (s's mean interpolated linearly onto t_k where its times differ):
//   max_abs_delta_r = max_{c,k} |R̄_{s,c}(t_k) − R̄_{ref,c}(t_k)|                       [-]
//   t_x: first time R̄ ≤ 1 − x, linear interpolation between samples (x = 0.5: t50, x = 0.9: t90, in s;
//        for R = exp(−k t): t50 = ln 2 / k, t90 = ln 10 / k)
//   tx_rel_err = max_c |t_x(R̄_{s,c}) − t_x(R̄_{ref,c})| / t_x(R̄_{ref,c})                 [-]
//        over the classes where both curves reach 1 − x; NaN if no class does (e.g. oversize only).
// Reference noise (how much of max_abs_delta_r the seeds alone explain):
//   reference_noise = max_{i ∈ ref, c, k} |R_{ref,i,c}(t_k) − R̄_{ref,c}(t_k)|  (NaN with < 2 done seeds).
// A tolerance below about reference_noise cannot be met reliably by any setting with as many seeds.
//
// Cost per setting: medians over its done runs of the stored cpu_time_s and wall_time_s (settling +
// vibration, s), particle_steps (Σ over vibration steps of the particles still simulated) and
// particle_steps_per_s (particle_steps / vibration CPU s), dt_s (s), sphere_steps (Σ over vibration
// steps of the spheres simulated, clump members counted; NaN for runs stored without it).
//
// Axes. Every axis is either a numerical setting (is_numerical_setting: /run/..., the stiffness or
// collision time of a contact kind, a clump's sphere count) or a physical parameter (frequency,
// amplitude, aperture, ...). A study needs at least one numerical-setting axis (std::invalid_argument
// naming the axes otherwise: comparing operating points against one of them is not a study; use
// rank or predict). Physical axes define operating points: each operating point (one value per
// physical axis) is a study of its own, with its own reference, and a setting is compared only with
// the reference of its operating point (SettingSummary::reference).
//
// Reference choice, per operating point: options.reference if given: the one setting of the point
// whose values equal the given ones (an axis may be named by its pointer or, if unique, its last
// token; values compared as numbers where both parse as numbers, a bare word matches a JSON string,
// else JSON text equality; std::invalid_argument naming the reference if it names no axis or a
// physical one, matches no or several settings, or its setting has no done run). Otherwise, among
// the settings with a done run and no unstable run (eligible), by accuracy, never by cost:
//   1. the most accurate scheme: the highest (contact_order, smooth_order) of its /run/integrator
//      (solver/integrate/integrator.h); if two different schemes share the highest orders the study
//      cannot tell and throws std::invalid_argument asking for --reference;
//   2. of that scheme, the finest time step: the smallest median dt_s (relative slack 1e-9);
//   3. then the largest median_sphere_steps (finest clump resolution; skipped when an eligible
//      setting of the point has none: runs stored before they were recorded), then the largest
//      median_particle_steps (runs stored without sphere-steps), then the earliest in sweep order.
// Runs stored without dt_s (NaN) rank after every finite dt_s.
// Verdict of a setting, the first rule that applies:
//   reference  it is the reference setting;
//   unstable   at least one of its runs failed with class "unstable" (a setting whose outcome depends
//              on the seed is not stable; the stability map must show the border);
//   failed     no run is done and at least one failed for another reason (timeout, crash, ...);
//   no_data    no run is done (queued, running, cancelled), or max_abs_delta_r is NaN (no curves or
//              no overlapping times with the reference);
//   wrong      max_abs_delta_r > options.tolerance_max_abs_delta_r;
//   ok         otherwise.
// Pareto front: among the settings with verdict reference, ok or wrong and finite median_cpu_s and
// max_abs_delta_r (the reference has 0), those not dominated by another of the same operating point
// (another with cpu ≤ and |ΔR| ≤ and at least one strictly less). The cheapest setting with verdict
// ok is on it.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace sievebench::jobs {

// Axis JSON Pointer, value as JSON text ("0.05", "\"gear5\""); numbers as jobs::number_text prints them.
using AxisValue = std::pair<std::string, std::string>;

// A setting for messages and tables: "pointer = value, pointer = value" in the given order;
// `empty_text` when the setting has no axis (e.g. "(base scene)").
std::string setting_text(const std::vector<AxisValue>& setting, const std::string& empty_text);

inline constexpr double kStudyNaN = std::numeric_limits<double>::quiet_NaN();

struct StudyCurve {
  int size_class = 0;  // class index of the scene
  std::string class_name;
  std::vector<double> t_s, remaining_fraction;  // s since vibration start; [-], ascending t_s
};

// One job of the sweep (input of the pure analysis).
struct StudyRunData {
  std::int64_t job_id = 0;
  std::uint64_t seed = 0;
  std::vector<AxisValue> setting;  // the job's axes in sweep order (replicate/seed not included)
  std::string state;               // jobs.state: done/failed/queued/running/cancelled
  std::string failure_class;       // latest attempt's class for failed jobs (e.g. "unstable"), else ""
  std::string failure_message;
  double cpu_time_s = kStudyNaN, wall_time_s = kStudyNaN, particle_steps = kStudyNaN,
         particle_steps_per_s = kStudyNaN, dt_s = kStudyNaN, sphere_steps = kStudyNaN;
  std::vector<StudyCurve> curves;  // residual mass fraction per size class (done runs)
};

struct StudyOptions {
  double tolerance_max_abs_delta_r = 0.02;  // verdict threshold on max |ΔR(t)| [-]
  std::vector<AxisValue> reference;         // empty: the most accurate setting (see above)
};

enum class Verdict { reference, ok, wrong, unstable, failed, no_data };
std::string to_string(Verdict);

struct SettingSummary {
  std::vector<AxisValue> setting;
  int n_runs = 0, n_done = 0, n_unstable = 0, n_failed = 0;  // n_failed = other failure classes
  double median_cpu_s = kStudyNaN, median_wall_s = kStudyNaN, median_particle_steps = kStudyNaN,
         median_particle_steps_per_s = kStudyNaN, dt_s = kStudyNaN, median_sphere_steps = kStudyNaN;
  double max_abs_delta_r = kStudyNaN;            // see the header comment; 0 for the reference
  double t50_rel_err = kStudyNaN, t90_rel_err = kStudyNaN;  // NaN where not reached
  Verdict verdict = Verdict::no_data;
  bool pareto = false;  // on the (median_cpu_s, max_abs_delta_r) Pareto front
  std::string failure_message;  // first failure message of an unstable/failed setting, else ""
  int reference = -1;           // index into Study::settings of its operating point's reference
  std::vector<AxisValue> operating_point;  // its values of the physical axes (empty without any)
};

struct Study {
  std::string sweep_name;
  std::int64_t sweep_id = 0;
  std::vector<std::string> axes;  // swept axis pointers in sweep order
  std::vector<std::string> physical_axes;  // the axes that are not numerical settings (operating points)
  StudyOptions options;           // options.reference filled with the first operating point's reference
  double reference_noise = kStudyNaN;      // the largest over the operating points' references
  int reference_index = -1;              // index into settings of the first point's reference, -1 if none
  std::vector<int> references;           // every operating point's reference (sweep order), -1 for none
  std::string reference_rule;            // how the references were chosen (for people)
  std::vector<SettingSummary> settings;  // sweep (expansion) order = first appearance in runs
};

// True for axes that are numerical settings of the same physics: /run/... (time step, integrator,
// neighbour skin, ...), /material/<kind>/collision_time_s and normal_stiffness_n_per_m (softened
// stiffness), /particles/classes/<k>/shape/{sphere_count, spheres_across, spheres_x|y|z} (clump
// resolution). Everything else is a physical parameter.
bool is_numerical_setting(const std::string& axis_pointer);

// Pure. `runs` in job order; settings are grouped by equal AxisValue lists. With no setting that
// qualifies as a reference every setting gets its failure verdict or no_data and reference_index = -1.
Study analyse_study(std::string sweep_name, std::int64_t sweep_id, std::vector<std::string> axes,
                    const std::vector<StudyRunData>& runs, const StudyOptions& options);

// Reads the sweep (by name, or by numeric id) from the database at db_path on a read-only connection.
// std::runtime_error naming the sweep if it does not exist.
Study load_study(const std::string& db_path, const std::string& sweep_name_or_id, const StudyOptions& options);

// Linear interpolation of (t, y) at x (t ascending, x inside [t.front(), t.back()]); exact at the
// samples. Exposed for tests.
double interpolate_linear(const std::vector<double>& t, const std::vector<double>& y, double x);

}  // namespace sievebench::jobs
