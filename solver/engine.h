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
//   rebuild once the two largest displacements from the build sum to more than the skin
//   (velocity Verlet; other schemes: once one exceeds skin/2) -> forces -> second half ->
//   stability check.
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
#include <unordered_map>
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
// Where passed spheres wait for the next compaction (Engine::remove_passed): the k-th buried sphere
// at (0, 0, kBuriedZ + k kBuriedSpacing) m, 1000 km above the deck and 10 m from one another.
inline constexpr double kBuriedZ = 1.0e6;
inline constexpr double kBuriedSpacing = 10.0;
// Spatial reordering (Engine::set_spatial_sort): every 10th rebuild, from 4096 free spheres on (G1's
// 1310 spheres fit the L2 cache in any order and keep their packing order, hence their results).
inline constexpr int kSortEveryRebuilds = 10;
inline constexpr int kSortMinSpheres = 4096;

struct RemovedParticle {
  int particle_id = 0;
  int size_class = 0;
  double t_s = 0.0;
  int deck_contacts = 0;
  int origin = 0;    // ParticleState::origin of a free sphere (the reporting order); 0 for a clump
};

// Worst overlap ratio seen so far and the sphere it belongs to (-1: none above the start value).
// Combined in evaluation order with a strict '>', so every chunking keeps the first of equal maxima.
struct WorstOverlap {
  double ratio = 0.0;
  int index = -1;
  void take(double r, int i) {
    if (r > ratio) {
      ratio = r;
      index = i;
    }
  }
};

class Engine {
 public:
  // `scene` must be valid (validate()); the engine copies what it needs. dt from the scene.
  Engine(const Scene& scene, const std::vector<PlacedParticle>& particles);

  // Every sphere (free spheres first, then clump members; particles.h). The mutable accessor
  // compacts the arrays first (flush_removals); the const one, like inventory, kinetic_energy and
  // save_state, requires them compacted (std::logic_error otherwise).
  ParticleState& state() {
    flush_removals();
    return state_;
  }
  const ParticleState& state() const {
    require_flushed("state");
    return state_;
  }
  // Spheres that passed the pass plane under velocity Verlet stay buried in the arrays until the
  // next neighbour build (remove_passed in engine.cpp); this drops them now. Changes no result.
  void flush_removals();
  // The rigid clumps. After editing their state (v, L via set_omega, x, q) call prepare().
  BodyState& bodies() { return bodies_; }
  const BodyState& bodies() const { return bodies_; }
  int free_spheres() const { return n_free_ - static_cast<int>(buried_.size()); }
  // Particles (free spheres + clumps) and spheres (free + members) in the simulation.
  int particle_count() const { return free_spheres() + bodies_.size(); }
  int sphere_count() const { return state_.size() - static_cast<int>(buried_.size()); }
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

  // Saved beds (scene.h SavedState). save_state: everything the next step reads, at the end of the
  // current step. restore_state replaces prepare() for an engine built from
  // saved_state_particles(s) of the same scene classes: it copies the arrays back, rebuilds the
  // neighbour list from the saved build positions (pairs are sorted by (i, j), so the list equals the
  // saved run's) and reattaches the tangential springs, so that stepping on is bitwise identical for
  // the memoryless schemes (velocity_verlet, forward_euler, symplectic_euler; the others restart
  // their memory, as after prepare()). Throws std::invalid_argument if the layout does not match.
  SavedState save_state(SavedPhase phase, std::int64_t step) const;
  void restore_state(const SavedState& saved);

  const std::vector<RemovedParticle>& removed_last_step() const { return removed_; }
  const std::optional<Instability>& instability() const { return instability_; }

  double pass_plane_z() const { return z_pass_; }
  double deck_depth() const { return depth_; }
  double speed_limit() const { return speed_limit_; }
  double skin() const { return skin_; }
  double max_overlap_ratio() const { return max_overlap_ratio_; }
  std::int64_t neighbor_rebuilds() const { return neighbors_.builds(); }
  // Sphere-sphere pairs of the neighbour list, each tested for contact every step (centres within
  // the cutoff plus the skin at the last build; a buried sphere's pairs stay until the next build).
  std::int64_t pair_count() const { return static_cast<std::int64_t>(neighbors_.pairs().size()); }
  // Sphere-sphere pairs in contact at the last force evaluation (a pass over the pairs: O(pairs)).
  std::int64_t touching_pairs() const;
  const MaterialTable& material() const { return material_; }
  const Vec3& gravity() const { return gravity_; }
  // Threads of the force evaluation (from RunControl::threads; docs/threading.md). Any count gives
  // bitwise the same state as one thread; OMP_THREAD_LIMIT caps the threads actually started.
  int threads() const { return threads_; }
  void set_threads(int n);
  // Spatial reordering of the free spheres (memory locality, as LAMMPS's atom_modify sort): at every
  // `every_rebuilds`-th neighbour-list build, when at least `min_free_spheres` free spheres remain,
  // they are sorted by linked cell (columns of cells, y then x then z). Results depend on the
  // schedule only through the summation order of forces (round-off); outputs keep the original
  // order (ParticleState::origin). Default kSortEveryRebuilds / kSortMinSpheres; every = 0: never.
  void set_spatial_sort(int every_rebuilds, int min_free_spheres);
  std::int64_t spatial_sorts() const { return sorts_; }
  int n_classes() const { return n_classes_; }
  // Translational + rotational kinetic energy of the particles in the simulation [J].
  double kinetic_energy() const;

 private:
  template <class N, class T, class R>
  void compute_forces(const std::vector<N>& normal, const std::vector<T>& tangential, const std::vector<R>& rolling);
  void forces();
  struct KickPart;
  // Removes the spheres and bodies below z_pass_. `lowest_free_z`: the lowest free-sphere centre
  // height after the drift when the integrator reported it (then the free spheres are not scanned
  // unless it is below z_pass_), else -infinity. `parts`: the threaded kick's chunks, which list
  // their free spheres below z_pass_ (then no scan at all).
  void remove_passed(double lowest_free_z, const std::vector<KickPart>* parts = nullptr);
  void mark_buried();
  void compact_marked();
  void require_flushed(const char* what) const;
  void rebuild();
  void sync_members();
  void flag(int particle_id, const std::string& cause);
  void index_chunks();
  void sort_spheres();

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
  std::vector<int> buried_;    // passed free spheres still in the arrays, in burial order
  std::optional<Instability> instability_;
  std::unordered_map<int, double> body_diameter_;  // clump id -> its sieve diameter (for save_state)
  // Threads of the force loop, kicks and neighbour build (set_threads), and the spatial reordering
  // (sort_spheres: every sort_every_-th build from sort_min_ free spheres on).
  int threads_ = 1;
  int sort_every_ = kSortEveryRebuilds, sort_min_ = kSortMinSpheres;
  std::int64_t sorts_ = 0;
  std::vector<int> sort_key_, sort_count_, new_to_old_;
  // Chunks of the threaded force evaluation (index_chunks): first sphere and first pair per chunk,
  // cross pairs per chunk (pair indices), their forces, and the incoming cross pairs per sphere.
  bool chunks_indexed_ = false;
  // Chunk bounds of the last threaded neighbour build (rebuild), valid until the arrays change.
  std::vector<int> build_first_;
  bool build_split_valid_ = false;
  std::vector<int> chunk_first_, chunk_pair_, cross_first_, cross_pair_, incoming_first_, incoming_, incoming_fill_;
  // Cross pairs found per chunk, each list on cache lines of its own (no false sharing of the
  // vectors' end pointers between threads).
  struct alignas(64) CrossPart {
    std::vector<int> pairs;
  };
  std::vector<CrossPart> cross_parts_;
  std::vector<ContactForce> cross_cf_;
  std::vector<double> cross_ratio_;
  std::vector<std::uint8_t> cross_hit_;
  std::vector<WorstOverlap> worst_parts_;
  // Per chunk of the threaded kicks, each on cache lines of its own (no false sharing): the two
  // largest squared drifts, the lowest z [m], the first too fast sphere (-1: none), and the free
  // spheres of the chunk below the pass plane after the drift, in index order.
  struct alignas(64) KickPart {
    TopTwo top;
    double lowest_z = 0.0;
    int bad = -1;
    std::vector<int> passed;
  };
  std::vector<int> passed_;   // remove_passed: the free spheres below z_pass_ this step
  std::vector<KickPart> kick_parts_;
  double fused_kick_limit2_ = -1.0;       // >= 0: compute_forces kicks (threaded velocity Verlet)
};

// Default Verlet skin when the scene gives none: 0.25 of the smallest sphere or member diameter (G1: 0.75 mm; CPU
// time of G1 is flat within noise for skins 0.7-1.0 mm, 7 % slower at 0.45 mm, 15 % at 0.3 mm).
double default_skin(const Scene& scene);

}  // namespace sievebench::solver
