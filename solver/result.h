// RunResult: everything one DEM run produces. Plain values; SI units.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sievebench::solver {

struct ClassSummary {
  std::string name;
  // Sphere diameter; clumps: the sieve diameter (smallest square aperture passed in the best
  // orientation), by which clump samples are classed — as a sieve analysis would.
  double diameter_m = 0.0;
  double sieve_diameter_m = 0.0;              // = diameter_m (spheres and clumps)
  double volume_equivalent_diameter_m = 0.0;  // (6 V / pi)^(1/3); = diameter_m for spheres
  int member_spheres = 1;                     // spheres per particle (1 for a sphere)
  double particle_mass_kg = 0.0;  // mass of one particle of the class
  int initial_count = 0;          // on the screen at t = 0 (after settling)
  double initial_mass_kg = 0.0;
};

// One sieve interval of one class (scene /output/sieve_intervals_m): the particles of class
// `size_class` whose (sieve) diameter d satisfies lower_m <= d < upper_m.
struct IntervalSummary {
  int size_class = 0;
  double lower_m = 0.0;
  double upper_m = 0.0;
  int initial_count = 0;          // on the screen at t = 0
  double initial_mass_kg = 0.0;
  bool operator==(const IntervalSummary&) const = default;
};

// One output sample; t_s = 0 is the removal of the blanking plate (start of vibration).
struct ResidualSample {
  double t_s = 0.0;
  std::vector<double> mass_kg;    // remaining (not passed) mass per class
  std::vector<int> count;         // remaining count per class
  double kinetic_energy_j = 0.0;  // translational + rotational, remaining particles, lab frame
  // Per RunResult::intervals entry (empty without sieve intervals); they add up to the class values.
  std::vector<double> interval_mass_kg;
  std::vector<int> interval_count;
};

// A particle's centre dropped below the lowest position the deck underside reaches.
struct PassageEvent {
  int particle_id = 0;
  int size_class = 0;
  double t_s = 0.0;
  // Contact onsets with the deck surface (plate or mesh; not side walls or the blanking plate) during
  // the vibrated phase before passing: a step with deck contact after a step without. A contact
  // already in progress at t = 0 counts as one. 0 = passed without touching the deck.
  int deck_contacts = 0;
};

struct Diagnostics {
  std::int64_t steps = 0;              // settle + vibrate
  std::int64_t settle_steps = 0;
  double dt_s = 0.0;
  double min_contact_time_s = 0.0;     // smallest contact time over all pair kinds the scene can form
  double max_overlap_ratio = 0.0;      // max over the run of overlap / diameter of the smaller sphere
  double settle_wall_s = 0.0, settle_cpu_s = 0.0;
  double vibrate_wall_s = 0.0, vibrate_cpu_s = 0.0;
  double wall_time_s = 0.0, cpu_time_s = 0.0;
  std::int64_t particle_steps = 0;     // sum over vibrate steps of particles (spheres + clumps) in the simulation
  double particle_steps_per_s = 0.0;   // particle_steps / vibrate_cpu_s
  std::int64_t sphere_steps = 0;       // same, counting every free sphere and clump member sphere
  double sphere_steps_per_s = 0.0;     // sphere_steps / vibrate_cpu_s
  std::int64_t pair_steps = 0;         // sum over vibrate steps of the neighbour-list pairs tested (Engine::pair_count)
  // Mean over the vibrate output times of the coordination number 2 C / N (C sphere-sphere
  // contacts, N spheres in the simulation; walls and deck not counted); 0 without such samples.
  double mean_coordination = 0.0;
  double pass_plane_z_m = 0.0;         // passage criterion plane (deck frame)
  std::int64_t neighbor_rebuilds = 0;
  double neighbor_skin_m = 0.0;
};

// Why a run ended before its simulated time.
enum class StopReason { completed, unstable, stopped_by_hook };

// Typed blow-up report: the run ends cleanly, results up to `t_s` are kept, never NaN.
struct Instability {
  double t_s = 0.0;          // simulation time (negative during settling)
  int particle_id = -1;
  std::string cause;         // "non-finite state", "overlap 0.31 of radius > 0.25", "speed 51 m/s > 12 m/s"
};

struct RunResult {
  std::vector<ClassSummary> classes;
  std::vector<ResidualSample> samples;   // every output interval from t = 0 to the end
  // Class-major: entry k * n_intervals + j is class k, interval j (all pairs, also empty ones).
  std::vector<IntervalSummary> intervals;
  std::vector<PassageEvent> passages;    // in time order
  Diagnostics diagnostics;
  StopReason stop_reason = StopReason::completed;
  std::optional<Instability> instability;
};

}  // namespace sievebench::solver
