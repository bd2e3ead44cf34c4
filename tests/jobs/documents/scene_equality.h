// Field-by-field equality of solver::Scene for round-trip tests (scene.h declares no comparisons).
// Doubles compare exactly: a round trip through JSON must reproduce every bit.
#pragma once

#include <ostream>

#include "solver/scene.h"

namespace sievebench::solver {

inline bool operator==(const SphereShape&, const SphereShape&) { return true; }
inline bool operator==(const SizeClass& a, const SizeClass& b) {
  return a.name == b.name && a.diameter_m == b.diameter_m && a.count == b.count &&
         a.mass_fraction == b.mass_fraction && a.shape == b.shape;
}
inline bool operator==(const RandomPacking& a, const RandomPacking& b) {
  return a.z_min_m == b.z_min_m && a.z_max_m == b.z_max_m && a.min_gap_m == b.min_gap_m &&
         a.max_attempts_per_particle == b.max_attempts_per_particle;
}
inline bool operator==(const PlacedParticle& a, const PlacedParticle& b) {
  return a.id == b.id && a.size_class == b.size_class && a.diameter_m == b.diameter_m && a.x_m == b.x_m &&
         a.y_m == b.y_m && a.z_m == b.z_m;
}
inline bool operator==(const ImportedPacking& a, const ImportedPacking& b) {
  return a.particles == b.particles && a.source == b.source;
}
inline bool operator==(const Particles& a, const Particles& b) {
  return a.classes == b.classes && a.density_kg_m3 == b.density_kg_m3 && a.total_mass_kg == b.total_mass_kg &&
         a.packing == b.packing;
}
inline bool operator==(const Material& a, const Material& b) {
  return a.particle_particle == b.particle_particle && a.particle_wall == b.particle_wall &&
         a.clip_attractive_normal_force == b.clip_attractive_normal_force;
}
inline bool operator==(const PunchedPlate& a, const PunchedPlate& b) {
  return a.aperture_m == b.aperture_m && a.bar_width_m == b.bar_width_m && a.hole == b.hole &&
         a.slot_length_m == b.slot_length_m;
}
inline bool operator==(const WovenWire& a, const WovenWire& b) {
  return a.aperture_m == b.aperture_m && a.wire_diameter_m == b.wire_diameter_m;
}
inline bool operator==(const Deck& a, const Deck& b) {
  return a.length_m == b.length_m && a.width_m == b.width_m && a.thickness_m == b.thickness_m &&
         a.inclination_rad == b.inclination_rad && a.side_wall_height_m == b.side_wall_height_m &&
         a.surface == b.surface;
}
inline bool operator==(const LinearMotion& a, const LinearMotion& b) {
  return a.frequency_hz == b.frequency_hz && a.amplitude_m == b.amplitude_m &&
         a.stroke_angle_rad == b.stroke_angle_rad;
}
inline bool operator==(const CircularMotion& a, const CircularMotion& b) {
  return a.frequency_hz == b.frequency_hz && a.radius_m == b.radius_m;
}
inline bool operator==(const EllipticalMotion& a, const EllipticalMotion& b) {
  return a.frequency_hz == b.frequency_hz && a.major_amplitude_m == b.major_amplitude_m &&
         a.minor_amplitude_m == b.minor_amplitude_m && a.angle_rad == b.angle_rad;
}
inline bool operator==(const FixedTimeStep& a, const FixedTimeStep& b) { return a.dt_s == b.dt_s; }
inline bool operator==(const ContactTimeFraction& a, const ContactTimeFraction& b) {
  return a.fraction == b.fraction;
}
inline bool operator==(const AutoResolution& a, const AutoResolution& b) {
  return a.tolerance_max_abs_delta_r == b.tolerance_max_abs_delta_r && a.study == b.study &&
         a.pilot_seeds == b.pilot_seeds && a.pilot_time_s == b.pilot_time_s;
}
inline bool operator==(const RunControl& a, const RunControl& b) {
  return a.settle_time_s == b.settle_time_s && a.simulated_time_s == b.simulated_time_s &&
         a.output_interval_s == b.output_interval_s && a.time_step == b.time_step &&
         a.allow_unsafe_time_step == b.allow_unsafe_time_step && a.seed == b.seed &&
         a.neighbor_skin_m == b.neighbor_skin_m && a.deletion_depth_m == b.deletion_depth_m &&
         a.integrator == b.integrator && a.resolution == b.resolution;
}
inline bool operator==(const Scene& a, const Scene& b) {
  return a.name == b.name && a.particles == b.particles && a.material == b.material && a.deck == b.deck &&
         a.motion == b.motion && a.run == b.run && a.gravity_m_s2 == b.gravity_m_s2;
}

}  // namespace sievebench::solver
