// ContactGeometry: what the narrow phase hands to the contact laws for one contact of particle i
// with body j (another particle or a wall feature). Laws consume only this plus their parameters.
#pragma once

#include "solver/types.h"

namespace sievebench::solver {

// Geometric part from the narrow phase: unit normal pointing from body j towards particle i's centre,
// and overlap delta = r_i (+ r_j) - distance (> 0 when touching).
struct ContactPoint {
  Vec3 normal = Vec3::UnitZ();
  double overlap = 0.0;
};

struct ContactGeometry {
  Vec3 normal = Vec3::UnitZ();  // from j to i, unit
  double overlap = 0.0;         // delta [m]
  Vec3 point = Vec3::Zero();    // contact point x_i - lever_i n [m]
  Vec3 v_rel = Vec3::Zero();    // velocity of i's material point minus j's at the contact [m/s]
  Vec3 omega_rel = Vec3::Zero();  // omega_i - omega_j [rad/s]
  double lever_i = 0.0;         // contact radius of i: r_i - delta/2 (G1 convention) [m]
  double lever_j = 0.0;         // contact radius of j (0 for a wall) [m]
  double r_eff = 0.0;           // R* = r_i r_j/(r_i + r_j); r_i against a wall [m]
  double m_eff = 0.0;           // m* [kg]

  double normal_speed() const { return v_rel.dot(normal); }   // < 0 while approaching
  Vec3 tangential_velocity() const { return v_rel - normal_speed() * normal; }
};

// Scalar normal force on particle i along the contact normal n (> 0 repulsive): what every normal
// law returns.
struct NormalForce {
  double total = 0.0;    // includes damping [N]
  double elastic = 0.0;  // spring part only (used by rolling resistance) [N]
};

// What a law's parameter derivation and contact time know of one pair (two sphere classes, or a
// sphere class against a wall): reduced mass and radius, the smaller radius and the density.
struct PairScale {
  double m_eff_kg = 0.0;        // m* = m_i m_j/(m_i + m_j); m_i against a wall
  double r_eff_m = 0.0;         // R* = r_i r_j/(r_i + r_j); r_i against a wall
  double r_min_m = 0.0;         // min(r_i, r_j) (wall: r_i)
  double density_kg_m3 = 0.0;   // particle density
};

// Law traits of one normal-law parameter struct P (solver/scene.h NormalLawParams): its per-pair
// Coefficients and its Normal and Tangential force laws. Each law header specialises it.
template <class P>
struct LawOf;

// Completes the geometry of particle i (centre x_i, radius r_i, velocity v_i, spin w_i) touching a
// particle j. Contact radii r - delta/2; relative velocity at the contact point
//   v_rel = v_i - v_j + n x (lever_i w_i + lever_j w_j).
// Always inlined (as the laws' kernels): the engine's contact loop relies on `flatten`, which GCC
// does not always honour for a call in a function as large as Engine::compute_forces; a call per
// touching pair cost G1's settling 9 % when it stayed out of line.
[[gnu::always_inline]] inline ContactGeometry sphere_sphere_geometry(const ContactPoint& cp, const Vec3& x_i, double r_i, const Vec3& v_i,
                                              const Vec3& w_i, double r_j, const Vec3& v_j, const Vec3& w_j,
                                              double m_eff) {
  ContactGeometry g;
  g.normal = cp.normal;
  g.overlap = cp.overlap;
  g.lever_i = r_i - 0.5 * cp.overlap;
  g.lever_j = r_j - 0.5 * cp.overlap;
  g.point = x_i - g.lever_i * cp.normal;
  g.v_rel = v_i - v_j + cp.normal.cross(g.lever_i * w_i + g.lever_j * w_j);
  g.omega_rel = w_i - w_j;
  g.r_eff = r_i * r_j / (r_i + r_j);
  g.m_eff = m_eff;
  return g;
}

// Same against a rigid wall feature translating with velocity v_wall (no wall spin).
[[gnu::always_inline]] inline ContactGeometry sphere_wall_geometry(const ContactPoint& cp, const Vec3& x_i, double r_i, const Vec3& v_i,
                                            const Vec3& w_i, const Vec3& v_wall, double m_i) {
  ContactGeometry g;
  g.normal = cp.normal;
  g.overlap = cp.overlap;
  g.lever_i = r_i - 0.5 * cp.overlap;
  g.lever_j = 0.0;
  g.point = x_i - g.lever_i * cp.normal;
  g.v_rel = v_i - v_wall + cp.normal.cross(g.lever_i * w_i);
  g.omega_rel = w_i;
  g.r_eff = r_i;
  g.m_eff = m_i;
  return g;
}

}  // namespace sievebench::solver
