// Engine: the stepping core of one run — particle state, pair list, walls and deck, contact laws.
// run() (simulation.cpp) drives it through the settle/vibrate protocol; verification tests drive it
// directly (initial velocities, single contacts).
//
// Frame: deck-at-rest frame (inertial; tilted by the inclination, gravity rotated into it). The
// deck, its side walls and the blanking plate translate rigidly by the prescribed displacement X(t);
// wall contacts use the deck velocity V(t).
//
// Clumps (bodies.h): rigid bodies whose member spheres enter the pair list and the narrow phase as
// ordinary spheres (never paired with a member of the same body); member forces are summed into the
// body force and torque about the centre of mass. Tangential histories are per sphere pair
// (member-member, member-sphere) and per member-wall feature.
//
// One step (scheme from RunControl::integrator, integrate/integrator.h; default velocity Verlet):
//   first half -> t += dt -> passage check (centre, clumps: centre of mass, below z_pass: removed,
//   reported; the scheme's per-particle memory is compacted with the state) -> neighbour
//   rebuild if some particle moved > skin/2 -> forces -> second half -> stability check.
// Between the two halves the state shows the velocity the scheme wants the force evaluation to see
// (velocity Verlet: half-step; verlet_corrected: full-step estimate; gear5: predicted); outside a
// step() it is the velocity at time(). prepare() (re)starts the scheme's memory (Gear derivatives).
//
// Stability (StopReason::unstable): a non-finite state, an overlap > 0.25 of the smaller radius
// (linear contact laws are meant for overlaps of ~1 %: a quarter radius means the time step or
// stiffness is far off), or a speed s = sqrt(|v|^2 + |w r|^2) above
//   v_max = 10 (V_deck,peak + sqrt(2 g H) + v_0,max),  H = fill height + side-wall height + depth,
// i.e. ten times anything gravity, the deck or the initial state can give a particle.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solver/bodies.h"
#include "solver/contact/collide.h"
#include "solver/contact/contact_law.h"
#include "solver/deck/deck_geometry.h"
#include "solver/deck/deck_motion.h"
#include "solver/integrate/integrator.h"
#include "solver/material.h"
#include "solver/neighbor/neighbor_list.h"
#include "solver/particles.h"
#include "solver/result.h"
#include "solver/scene.h"

namespace sievebench::solver {

inline constexpr double kUnstableOverlapRatio = 0.25;   // of the smaller radius
inline constexpr double kSpeedLimitFactor = 10.0;

struct RemovedParticle {
  int particle_id = 0;
  int size_class = 0;
  double t_s = 0.0;
  int deck_contacts = 0;
};

class Engine {
 public:
  // `scene` must be valid (validate()); the engine copies what it needs. dt from the scene.
  Engine(const Scene& scene, const std::vector<PlacedParticle>& particles);

  // Every sphere (free spheres first, then clump members; particles.h).
  ParticleState& state() { return state_; }
  const ParticleState& state() const { return state_; }
  // The rigid clumps. After editing their state (v, L via set_omega, x, q) call prepare().
  BodyState& bodies() { return bodies_; }
  const BodyState& bodies() const { return bodies_; }
  int free_spheres() const { return n_free_; }
  // Particles (free spheres + clumps) and spheres (free + members) in the simulation.
  int particle_count() const { return n_free_ + bodies_.size(); }
  int sphere_count() const { return state_.size(); }
  // Remaining mass and count per class (free spheres and clumps).
  void inventory(std::vector<double>& mass_kg, std::vector<int>& count) const;
  // Deck-contact onset counters restart: 1 for a particle touching the deck now, else 0.
  void reset_deck_onsets();

  double time() const { return t_; }
  void set_time(double t_s) { t_ = t_s; }
  double dt() const { return dt_; }
  void set_dt(double dt_s) { dt_ = dt_s; }

  // Deck follows kinematics(motion, t - origin) when moving, rests at X = 0 otherwise.
  void set_deck_moving(bool moving, double origin_s = 0.0);
  void set_blanking_plate(bool present) { blanking_ = present; }
  bool deck_moving() const { return deck_moving_; }
  DeckKinematics deck_state() const;

  // Places clump members from their bodies, evaluates forces for the current state (call once before
  // stepping, and after editing the state) and refreshes the speed limit with the current velocities.
  void prepare();
  // Advances one time step. Particles removed in this step are in removed_last_step().
  void step();

  const std::vector<RemovedParticle>& removed_last_step() const { return removed_; }
  const std::optional<Instability>& instability() const { return instability_; }

  double pass_plane_z() const { return z_pass_; }
  double deck_depth() const { return depth_; }
  double speed_limit() const { return speed_limit_; }
  double skin() const { return skin_; }
  double max_overlap_ratio() const { return max_overlap_ratio_; }
  std::int64_t neighbor_rebuilds() const { return neighbors_.builds(); }
  const MaterialTable& material() const { return material_; }
  const Vec3& gravity() const { return gravity_; }
  int n_classes() const { return n_classes_; }
  // Translational + rotational kinetic energy of the particles in the simulation [J].
  double kinetic_energy() const;

 private:
  template <class N, class T, class R>
  void compute_forces(const std::vector<N>& normal, const std::vector<T>& tangential, const std::vector<R>& rolling);
  void forces();
  void remove_passed();
  void rebuild();
  void sync_members();
  void flag(int particle_id, const std::string& cause);

  ParticleState state_;
  BodyState bodies_;
  int n_free_ = 0;             // free spheres: state_ indices [0, n_free_)
  std::vector<int> body_old_to_new_;
  NeighborList neighbors_;
  MaterialTable material_;
  MixedLawTable<NormalLaw> normal_laws_;
  MixedLawTable<TangentialLaw> tangential_laws_;
  LawTable<RollingLaw> rolling_laws_;
  Integrator integrator_ = VelocityVerlet{};  // mutable scheme state (integrate/integrator.h)
  DeckGeometry deck_;
  DeckMotion motion_;
  int n_classes_ = 0;
  int wall_kind0_ = 0;         // law index of particle-wall kinds: wall_kind0_ + class
  double dt_ = 0.0;
  double t_ = 0.0;
  bool deck_moving_ = false;
  double motion_origin_ = 0.0;
  bool blanking_ = false;
  Vec3 gravity_ = Vec3::Zero();
  double half_length_ = 0.0, half_width_ = 0.0, depth_ = 0.0;
  double z_pass_ = 0.0;
  double skin_ = 0.0;
  double speed_base_ = 0.0;    // V_deck,peak + sqrt(2 g H)
  double speed_limit_ = 0.0;
  double max_overlap_ratio_ = 0.0;
  bool need_rebuild_ = true;
  std::vector<RemovedParticle> removed_;
  std::vector<int> old_to_new_;
  std::optional<Instability> instability_;
};

// Default Verlet skin when the scene gives none: 0.25 of the smallest sphere or member diameter (G1: 0.75 mm; CPU
// time of G1 is flat within noise for skins 0.7-1.0 mm, 7 % slower at 0.45 mm, 15 % at 0.3 mm).
double default_skin(const Scene& scene);

}  // namespace sievebench::solver
