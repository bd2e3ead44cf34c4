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
#include <type_traits>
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
  // 1 while walls[i].n > 0: the loop over spheres reads this byte first, so that a sphere touching
  // no wall costs no load of its 228-byte WallSlots (on a large bed those loads miss the cache).
  std::vector<std::uint8_t> has_walls;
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
    has_walls.push_back(0);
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
  // The prefix before the first removed sphere stays where it is; of the wall slots only the used
  // ones move (slots at and beyond WallSlots::n are never read). On large beds a removal happens
  // every few steps, and the full copy of every array was ~8 % of a step (G3).
  void compact(const std::vector<int>& old_to_new) {
    const Compaction plan = compaction(old_to_new);
    for (int a = 0; a < kArrays; ++a) compact_array(a, plan);
  }
  // A compaction as compact_array() applies it: the map, the first index that moves and the count
  // kept, found once for all the arrays.
  struct Compaction {
    const std::vector<int>& old_to_new;
    size_t first = 0;
    size_t kept = 0;
  };
  static Compaction compaction(const std::vector<int>& old_to_new) {
    size_t first = 0;
    while (first < old_to_new.size() && old_to_new[first] == static_cast<int>(first)) ++first;
    return {old_to_new, first, static_cast<size_t>(kept(old_to_new))};
  }
  // One array of compact(), a in [0, kArrays): the arrays are independent, so that several threads
  // may compact different ones at once (Engine::remove_passed).
  void compact_array(int a, const Compaction& plan) {
    const std::vector<int>& old_to_new = plan.old_to_new;
    const size_t n = old_to_new.size();
    visit_array(a, [&](auto& arr) {
      using T = typename std::decay_t<decltype(arr)>::value_type;
      for (size_t k = plan.first; k < n; ++k) {
        const int to = old_to_new[k];
        if (to < 0) continue;
        if constexpr (std::is_same_v<T, WallSlots>) {
          WallSlots& d = arr[static_cast<size_t>(to)];
          const WallSlots& src = arr[k];
          d.n = src.n;
          for (int s = 0; s < src.n; ++s) {
            d.feature[static_cast<size_t>(s)] = src.feature[static_cast<size_t>(s)];
            d.history[static_cast<size_t>(s)] = src.history[static_cast<size_t>(s)];
          }
        } else {
          arr[static_cast<size_t>(to)] = arr[k];
        }
      }
      arr.resize(plan.kept);
    });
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

  // The per-sphere arrays, by number (every one must be listed: compaction and reordering go
  // through this list only).
  static constexpr int kArrays = 18;
  template <class F>
  void visit_array(int a, F&& f) {
    switch (a) {
      case 0: return f(x);
      case 1: return f(v);
      case 2: return f(omega);
      case 3: return f(force);
      case 4: return f(torque);
      case 5: return f(x_build);
      case 6: return f(radius);
      case 7: return f(mass);
      case 8: return f(inv_mass);
      case 9: return f(inv_inertia);
      case 10: return f(id);
      case 11: return f(size_class);
      case 12: return f(body);
      case 13: return f(deck_onsets);
      case 14: return f(on_deck);
      case 15: return f(walls);
      case 16: return f(origin);
      case 17: return f(has_walls);
      default: return;
    }
  }
  template <class F>
  void for_each_array(F&& f) {
    for (int a = 0; a < kArrays; ++a) visit_array(a, f);
  }

 private:
  static int kept(const std::vector<int>& old_to_new) {
    int n = 0;
    for (const int k : old_to_new) n += k >= 0;
    return n;
  }
};

}  // namespace sievebench::solver
