// ParticleState: the spheres still in the simulation, struct of arrays (deck-at-rest frame, SI).
// Free spheres come first (indices [0, n_free)), then the member spheres of the clumps, grouped by
// body in body order (bodies.h); compaction keeps that layout. A member's x, v, omega are set from
// its body for every force evaluation (v = V + omega x r, omega = body omega); between the second
// half-step and the next force evaluation the body's V and omega are the current ones (velocity
// Verlet does not update members it would overwrite before any use: read member velocities as
// V + omega x (x_i - X), as the solver's frames do). A member's mass is the BODY mass (the wall m_eff
// of its contacts) and inv_mass = inv_inertia = 0 (the sphere integrator must not move it).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "solver/types.h"

namespace sievebench::solver {

// Particle-wall contact history slots of one particle (keyed by feature id, deck_geometry.h).
inline constexpr int kMaxWallSlots = 8;
struct WallSlots {
  int n = 0;
  std::array<int, kMaxWallSlots> feature{};
  std::array<Vec3, kMaxWallSlots> history{};
};

struct ParticleState {
  std::vector<Vec3> x, v, omega, force, torque;
  std::vector<Vec3> x_build;          // positions at the last neighbour-list build
  std::vector<double> radius, mass, inv_mass, inv_inertia;  // I = m d^2 / 10 (solid sphere)
  std::vector<int> id, size_class;    // members: the body's id and class
  std::vector<int> body;              // -1 for a free sphere, else the body index
  std::vector<int> deck_onsets;       // contact onsets with the deck surface (see Engine)
  std::vector<std::uint8_t> on_deck;  // touched the deck surface in the last force evaluation
  std::vector<WallSlots> walls;
  // Index of the sphere at creation (add order): spatial reordering (Engine::rebuild) permutes the
  // free spheres, outputs list spheres in origin order (the order of the packing).
  std::vector<int> origin;

  int size() const { return static_cast<int>(x.size()); }

  void add(int particle_id, int cls, double r, double m, const Vec3& position) {
    x.push_back(position);
    v.push_back(Vec3::Zero());
    omega.push_back(Vec3::Zero());
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    x_build.push_back(position);
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
    id.push_back(particle_id);
    size_class.push_back(cls);
    body.push_back(-1);
    deck_onsets.push_back(0);
    on_deck.push_back(0);
    walls.emplace_back();
    origin.push_back(static_cast<int>(origin.size()));
  }

  // A member sphere of body `b` (body mass m).
  void add_member(int body_id, int cls, int b, double r, double m, const Vec3& position) {
    add(body_id, cls, r, m, position);
    inv_mass.back() = 0.0;
    inv_inertia.back() = 0.0;
    body.back() = b;
  }

  // Keeps particles with old_to_new[k] >= 0 (order preserved; old_to_new must be monotone).
  void compact(const std::vector<int>& old_to_new) {
    auto squeeze = [&](auto& a) {
      for (size_t k = 0; k < old_to_new.size(); ++k)
        if (old_to_new[k] >= 0) a[old_to_new[k]] = a[k];
      a.resize(static_cast<size_t>(kept(old_to_new)));
    };
    for_each_array(squeeze);
  }

  // Reorders: the sphere at old index new_to_old[k] moves to index k (a permutation of [0, size())).
  void permute(const std::vector<int>& new_to_old) {
    auto gather = [&](auto& a) {
      auto out = a;
      for (size_t k = 0; k < new_to_old.size(); ++k) out[k] = a[new_to_old[k]];
      a.swap(out);
    };
    for_each_array(gather);
  }

  template <class F>
  void for_each_array(F&& f) {
    f(x), f(v), f(omega), f(force), f(torque), f(x_build);
    f(radius), f(mass), f(inv_mass), f(inv_inertia);
    f(id), f(size_class), f(body), f(deck_onsets), f(on_deck), f(walls), f(origin);
  }

 private:
  static int kept(const std::vector<int>& old_to_new) {
    int n = 0;
    for (const int k : old_to_new) n += k >= 0;
    return n;
  }
};

}  // namespace sievebench::solver
