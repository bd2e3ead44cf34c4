// BodyState: the rigid multi-sphere clumps still in the simulation, struct of arrays (deck-at-rest
// frame, SI). Body k owns the member spheres [first[k], first[k] + offsets[shape[k]].size()) of
// ParticleState; its frame is the principal frame of its inertia.
//
// State: centre of mass x, velocity v, orientation q (unit quaternion, body -> world), angular
// momentum L in the WORLD frame (conserved exactly by the free-rotation sub-steps,
// integrate/rigid_rotation.h), and omega = Q diag(1/I) Q^T L derived from q and L.
// Each body has the rotor symmetry of its shape (shape/rotor_symmetry.h); `by_rotor[s]` lists the
// bodies of symmetry s in body order (kept by add and compact), so the integrators run one loop per
// symmetry with no per-body branch.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "solver/shape/rotor_symmetry.h"
#include "solver/types.h"

namespace sievebench::solver {

struct BodyState {
  std::vector<Vec3> x, v, L, omega, force, torque;
  std::vector<Eigen::Quaterniond> q;
  std::vector<Eigen::Matrix3d> rot;         // rotation matrix of q (kept in step with q)
  std::vector<Vec3> pi;                     // scratch of the integrator: body-frame angular momentum
  std::vector<Vec3> inertia, inv_inertia;   // principal moments [kg m^2] and inverses
  std::vector<double> mass, inv_mass, bound_radius;
  std::vector<int> id, size_class, shape, first;
  std::vector<int> deck_onsets;             // contact onsets of any member with the deck surface
  std::vector<std::uint8_t> on_deck;
  std::vector<RotorSymmetry> rotor;
  std::array<std::vector<int>, kRotorSymmetries> by_rotor;
  // Member offsets in the body frame per shape (class), fixed for the run.
  std::vector<std::vector<Vec3>> offsets;

  int size() const { return static_cast<int>(x.size()); }
  int members(int k) const { return static_cast<int>(offsets[shape[k]].size()); }

  void add(int body_id, int cls, int shape_index, int first_member, double m, const Vec3& inertia_b, double r_bound,
           const Vec3& position, const Eigen::Quaterniond& orientation,
           RotorSymmetry symmetry = RotorSymmetry::asymmetric) {
    by_rotor[static_cast<int>(symmetry)].push_back(size());
    rotor.push_back(symmetry);
    x.push_back(position);
    v.push_back(Vec3::Zero());
    L.push_back(Vec3::Zero());
    omega.push_back(Vec3::Zero());
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    q.push_back(orientation.normalized());
    rot.push_back(q.back().toRotationMatrix());
    inertia.push_back(inertia_b);
    inv_inertia.push_back(inertia_b.cwiseInverse());
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    bound_radius.push_back(r_bound);
    id.push_back(body_id);
    size_class.push_back(cls);
    shape.push_back(shape_index);
    first.push_back(first_member);
    deck_onsets.push_back(0);
    on_deck.push_back(0);
  }

  // omega_world = Q diag(1/I) Q^T L (Q = rot[k]).
  Vec3 world_omega(int k) const { return rot[k] * inv_inertia[k].cwiseProduct(rot[k].transpose() * L[k]); }

  // Sets L from a world angular velocity (tests, initial conditions): L = Q diag(I) Q^T omega.
  void set_omega(int k, const Vec3& w) {
    rot[k] = q[k].toRotationMatrix();
    L[k] = rot[k] * inertia[k].cwiseProduct(rot[k].transpose() * w);
    omega[k] = world_omega(k);
  }

  // Keeps bodies with old_to_new[k] >= 0 (monotone); member indices `first` are recomputed from
  // `n_free` (the number of free spheres that precede the members).
  void compact(const std::vector<int>& old_to_new, int n_free) {
    auto squeeze = [&](auto& a) {
      for (size_t k = 0; k < old_to_new.size(); ++k)
        if (old_to_new[k] >= 0) a[old_to_new[k]] = a[k];
      int n = 0;
      for (const int k : old_to_new) n += k >= 0;
      a.resize(static_cast<size_t>(n));
    };
    squeeze(x), squeeze(v), squeeze(L), squeeze(omega), squeeze(force), squeeze(torque), squeeze(q), squeeze(rot);
    squeeze(inertia), squeeze(inv_inertia), squeeze(mass), squeeze(inv_mass), squeeze(bound_radius);
    squeeze(id), squeeze(size_class), squeeze(shape), squeeze(first), squeeze(deck_onsets), squeeze(on_deck);
    squeeze(rotor);
    for (auto& group : by_rotor) group.clear();
    for (int k = 0; k < size(); ++k) by_rotor[static_cast<int>(rotor[k])].push_back(k);
    int next = n_free;
    for (int k = 0; k < size(); ++k) {
      first[k] = next;
      next += members(k);
    }
  }
};

}  // namespace sievebench::solver
