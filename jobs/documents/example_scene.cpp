#include "jobs/documents/example_scene.h"

namespace sievebench::jobs {

nlohmann::json example_scene_json() {
  // Fill: 120 x 3 mm + 40 x 4.5 mm + 10 x 7 mm spheres = 5.4 cm^3 of solids in the 30 x 30 x 24.5 mm
  // fill box (solid fraction 0.24, below the ~0.38 jamming limit of random sequential addition).
  // Dropped from at most 25 mm, a sphere lands after sqrt(2 * 0.025 / 9.81) = 0.07 s; 0.15 s of
  // settling leaves the bed at rest on the blanking plate.
  return nlohmann::json::parse(R"({
    "name": "example",
    "particles": {
      "density_kg_m3": 2500,
      "classes": [
        {"name": "fines", "diameter_m": 0.003, "count": 120},
        {"name": "near", "diameter_m": 0.0045, "count": 40},
        {"name": "over", "diameter_m": 0.007, "count": 10}
      ],
      "packing": {"type": "random", "z_min_m": 0.0005, "z_max_m": 0.025, "min_gap_m": 0.00005}
    },
    "material": {
      "particle_particle": {"restitution": 0.5, "friction": 0.5, "rolling_friction": 0,
                            "normal_stiffness_n_per_m": 10000},
      "particle_wall": {"restitution": 0.5, "friction": 0.5, "rolling_friction": 0,
                        "normal_stiffness_n_per_m": 10000}
    },
    "deck": {
      "length_m": 0.03, "width_m": 0.03, "thickness_m": 0.001, "inclination_deg": 0,
      "side_wall_height_m": 0.03,
      "surface": {"type": "punched_plate", "aperture_m": 0.005, "bar_width_m": 0.001, "hole": "square"}
    },
    "motion": {"type": "linear", "frequency_hz": 25, "amplitude_m": 0.002, "stroke_angle_deg": 45},
    "run": {
      "settle_time_s": 0.15, "simulated_time_s": 1.0, "output_interval_s": 0.01,
      "time_step": {"fraction_of_contact_time": 0.05}, "seed": 1
    },
    "gravity_m_s2": 9.81
  })");
}

nlohmann::json demo_sweep_json() {
  // 3 frequencies x 2 amplitudes x 2 seeds = 12 runs of the example scene. Peak stroke acceleration
  // A (2 pi f)^2 / g spans 2.4 (20 Hz, 1.5 mm) to 9.1 (30 Hz, 2.5 mm): from a barely thrown bed to
  // a strongly thrown one.
  nlohmann::json sweep = nlohmann::json::parse(R"({
    "name": "demo",
    "axes": [
      {"path": "/motion/frequency_hz", "values": [20, 25, 30]},
      {"path": "/motion/amplitude_m", "values": [0.0015, 0.0025]}
    ],
    "mode": "grid",
    "replicates": 2,
    "priority": 0,
    "max_attempts": 3,
    "time_limit_s": 600,
    "fit_models": "all"
  })");
  sweep["base"] = example_scene_json();
  return sweep;
}

}  // namespace sievebench::jobs
