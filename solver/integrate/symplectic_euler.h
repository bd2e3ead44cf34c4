// Symplectic (semi-implicit) Euler, kick then drift. With F_n = F(x_n, v_n):
//   first_half:  v_{n+1} = v_n + dt F_n/m;  w_{n+1} = w_n + dt T_n/I;  x_{n+1} = x_n + dt v_{n+1}
//   (forces then at x_{n+1} with v_{n+1}, w_{n+1}: the state's own velocity)
//   second_half: nothing to integrate; stability screen only.
// Global order 1; symplectic for position-only forces (an undamped oscillator is stable for
// w dt < 2 with bounded energy error). Its positions are those of leapfrog; the velocity it reports
// is leapfrog's half-step velocity v(t + dt/2), hence the O(dt) error. Free fall from rest:
// v_n = -g t_n exactly, z_n = z_0 - g t_n^2/2 - g t_n dt/2.
// Rigid clumps: V += dt F/m;  X += dt V;  L += dt T;  q <- free rotation over dt with the new L
// (rigid_rotation.h: symplectic splitting, L conserved exactly without torque, bounded O(dt^2)
// energy error; exact flow for symmetric and spherical tops); members from the new pose and velocities.
#pragma once

#include "solver/integrate/rigid_rotation.h"
#include "solver/integrate/scheme_support.h"

namespace sievebench::solver {

struct SymplecticEuler {};

inline double first_half(const SymplecticEuler&, ParticleState& p, int n, double dt) {
  double max_d2 = 0.0;
  for (int i = 0; i < n; ++i) {
    p.v[i] += (dt * p.inv_mass[i]) * p.force[i];
    p.omega[i] += (dt * p.inv_inertia[i]) * p.torque[i];
    p.x[i] += dt * p.v[i];
    const double d2 = (p.x[i] - p.x_build[i]).squaredNorm();
    max_d2 = d2 > max_d2 ? d2 : max_d2;
  }
  return max_d2;
}

inline int second_half(const SymplecticEuler&, ParticleState& p, int n, double, double speed2_limit) {
  for (int i = 0; i < n; ++i)
    if (sphere_too_fast(p, i, speed2_limit)) return i;
  return -1;
}

inline double first_half(const SymplecticEuler&, BodyState& b, ParticleState& p, double dt) {
  double max_d2 = 0.0;
  for (int k = 0; k < b.size(); ++k) {
    b.v[k] += (dt * b.inv_mass[k]) * b.force[k];
    b.x[k] += dt * b.v[k];
    b.L[k] += dt * b.torque[k];
    free_rotation(b.q[k], b.rot[k], b.L[k], b.inv_inertia[k], dt, b.rotor[k]);
    const double d2 = refresh_body(b, k, p, true);
    max_d2 = d2 > max_d2 ? d2 : max_d2;
  }
  return max_d2;
}

inline int second_half(const SymplecticEuler&, BodyState& b, ParticleState&, double, double speed2_limit) {
  for (int k = 0; k < b.size(); ++k)
    if (body_too_fast(b, k, speed2_limit)) return k;
  return -1;
}

}  // namespace sievebench::solver
