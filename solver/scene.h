// Scene: the complete, plain-value description of one batch-screening DEM run.
//
// Contract: SI units everywhere (metres, kilograms, seconds, radians); no behaviour, no hidden state.
// A Scene plus its seed fully determines a run (same build => bitwise identical RunResult).
// JSON I/O lives in jobs/scene_json.{h,cpp}; its keys mirror these fields with unit suffixes
// (e.g. `aperture_m`, `frequency_hz`, `stroke_angle_deg` -> stroke_angle_rad here).
//
// Frames: the deck frame has x along the deck length, y across, z normal to the deck surface,
// deck top at z = 0 at rest, centred at x = y = 0. With inclination alpha the deck frame is rotated
// by alpha about y relative to the world (gravity always -z_world).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "solver/result.h"

namespace sievebench::solver {

// Every struct here compares with a defaulted operator== (member by member, doubles exactly), so a
// new member takes part in the comparison without further code.

// ---- particles -------------------------------------------------------------------------------

// A single sphere of the class diameter.
struct SphereShape {
  bool operator==(const SphereShape&) const = default;
};

// Multi-sphere clumps (solver/shape/): rigid unions of member spheres. Every clump shape below is
// dimensionless; the solver scales it uniformly so that its SIEVE DIAMETER (smallest square
// aperture it passes in its best orientation, solver/shape/sieve_size.h) equals the class
// `diameter_m`. Member spheres may overlap (mass properties count the union once).

// Rod: `sphere_count` equal spheres of diameter d with centres equally spaced on a line; total
// length L = aspect_ratio * d (tip to tip). Requires aspect_ratio >= 1, sphere_count >= 2 and a
// centre spacing (L - d) / (sphere_count - 1) <= d (no gaps). Sieve diameter = d.
struct RodShape {
  double aspect_ratio = 3.0;
  int sphere_count = 3;
  bool operator==(const RodShape&) const = default;
};

// Platelet / disc: one layer of equal spheres of diameter t (the thickness) on a square lattice in
// the body x-y plane, `spheres_across` centres along a diameter D = aspect_ratio * t (rim to rim),
// keeping the lattice points within (D - t)/2 of the centre. aspect_ratio >= 1, spheres_across >= 2,
// lattice spacing (D - t)/(spheres_across - 1) <= t.
struct DiscShape {
  double aspect_ratio = 4.0;
  int spheres_across = 4;
  bool operator==(const DiscShape&) const = default;
};

// Cuboid: nx x ny x nz lattice of equal spheres of diameter d, centre spacing spacing_ratio * d
// (spacing_ratio in (0, 1]: touching at 1, overlapping below).
struct CuboidShape {
  int nx = 2, ny = 2, nz = 2;
  double spacing_ratio = 1.0;
  bool operator==(const CuboidShape&) const = default;
};

// Four equal spheres of diameter d at the vertices of a regular tetrahedron of edge spacing_ratio * d
// (spacing_ratio in (0, 1]).
struct TetrahedronShape {
  double spacing_ratio = 1.0;
  bool operator==(const TetrahedronShape&) const = default;
};

// Two equal spheres of diameter d, centre distance spacing_ratio * d (in (0, 1]). Sieve diameter = d.
struct DumbbellShape {
  double spacing_ratio = 1.0;
  bool operator==(const DumbbellShape&) const = default;
};

// One member of a user-defined clump, in an arbitrary length unit: only ratios matter, the clump is
// scaled to the class diameter (sieve diameter).
struct ClumpMember {
  double x = 0.0, y = 0.0, z = 0.0;
  double radius = 0.0;
  bool operator==(const ClumpMember&) const = default;
};

// User-defined clump: 1 .. kMaxClumpMembers members (a one-member clump is a sphere treated as a
// rigid body: the check that the body path reproduces the sphere path).
struct UserClumpShape {
  std::vector<ClumpMember> members;
  bool operator==(const UserClumpShape&) const = default;
};

inline constexpr int kMaxClumpMembers = 512;

// Shapes a size class may use (closed set; adding one = a struct here + a row in
// solver/shape/shape_library.cpp + the JSON keyword row in jobs/documents/scene_json.cpp).
using ShapeSpec = std::variant<SphereShape, RodShape, DiscShape, CuboidShape, TetrahedronShape, DumbbellShape,
                               UserClumpShape>;

// ---- size distributions within a class (solver/size_distribution.h) ---------------------------

// Whether a continuous law describes the NUMBER of particles per size (q0) or their MASS (q3);
// q0(d) is proportional to q3(d) / d^3 (particle mass ~ d^3 at fixed shape and density).
enum class SizeBasis { number, mass };

// Uniform density over [min_m, max_m] (in the chosen basis).
struct UniformSize {
  bool operator==(const UniformSize&) const = default;
};
// Normal density of mean mean_m and standard deviation sd_m (> 0), truncated to [min_m, max_m].
struct NormalSize {
  double mean_m = 0.0;
  double sd_m = 0.0;
  bool operator==(const NormalSize&) const = default;
};
// Log-normal density: ln d normal with median median_m (> 0) and standard deviation sigma_ln (> 0),
// truncated to [min_m, max_m].
struct LogNormalSize {
  double median_m = 0.0;
  double sigma_ln = 0.0;
  bool operator==(const LogNormalSize&) const = default;
};
// One row of a sieve analysis: the mass fraction retained between two sieves, [lower_m, upper_m).
struct SieveFraction {
  double lower_m = 0.0;
  double upper_m = 0.0;
  double mass_fraction = 0.0;
  bool operator==(const SieveFraction&) const = default;
};
// Sieve-fraction table: contiguous, ascending intervals whose mass fractions sum to 1; within an
// interval the MASS density is uniform in d (the usual reading of a sieve analysis). Always by mass;
// min_m / max_m are the first lower and the last upper edge.
struct SieveTableSize {
  std::vector<SieveFraction> fractions;
  bool operator==(const SieveTableSize&) const = default;
};

using SizeLaw = std::variant<UniformSize, NormalSize, LogNormalSize, SieveTableSize>;

// Diameters (sieve diameters for clumps) of one class: drawn independently per particle from the
// number density of `law` on [min_m, max_m], from a stream of the scene seed (insertion.h).
struct SizeDistribution {
  SizeLaw law = UniformSize{};
  double min_m = 0.0;   // > 0
  double max_m = 0.0;   // > min_m
  SizeBasis basis = SizeBasis::number;  // sieve tables: mass
  bool operator==(const SizeDistribution&) const = default;
};

// One size class. Exactly one of `count` (> 0) or `mass_fraction` (in (0, 1]) is used:
// with mass fractions the class count is round(mass_fraction * total_mass_kg / particle mass)
// (with a distribution: the number-mean particle mass).
struct SizeClass {
  std::string name;            // e.g. "fines"; unique within the scene
  // Sphere diameter; for clump shapes the sieve diameter (the size a sieve analysis assigns the
  // particle), to which the clump geometry is scaled. > 0.
  double diameter_m = 0.0;
  std::optional<int> count;    // number of particles
  std::optional<double> mass_fraction;
  ShapeSpec shape = SphereShape{};
  // Polydisperse class: particle diameters follow this distribution; diameter_m is then its
  // mass-median diameter x50,3 (the reference size of the class: pair parameters, reports), inside
  // [min_m, max_m]. Unset: every particle has diameter_m.
  std::optional<SizeDistribution> distribution;
  bool operator==(const SizeClass&) const = default;
};

// Seeded random sequential addition, largest particles first, in the box (clumps: uniformly random
// orientation, the whole oriented body inside the box, member-sphere overlap checks; insertion.h)
// x in [-L/2 + r + gap, L/2 - r - gap], y likewise with W, z in [z_min_m + r, z_max_m - r]
// (deck frame). Overlaps with previously placed particles closer than `min_gap_m` are rejected;
// after `max_attempts_per_particle` failures for one particle the packing fails with a clear error.
struct RandomPacking {
  double z_min_m = 0.5e-3;     // lower face of the fill box above the deck top
  std::optional<double> z_max_m;  // upper face; default: side-wall height
  double min_gap_m = 0.05e-3;
  int max_attempts_per_particle = 100000;
  bool operator==(const RandomPacking&) const = default;
};

// One particle placed explicitly (deck frame, before settling).
// Clumps: (x, y, z) is the centre of mass and q the unit quaternion (w, x, y, z) rotating the body
// (principal) frame into the deck frame; spheres ignore q. CSV imports give the identity.
// Optional initial velocity (m/s) and angular velocity (rad/s, world frame) from a CSV import.
struct PlacedParticle {
  int id = 0;
  int size_class = 0;          // index into Particles::classes
  double diameter_m = 0.0;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double qw = 1.0, qx = 0.0, qy = 0.0, qz = 0.0;
  double vx_m_s = 0.0, vy_m_s = 0.0, vz_m_s = 0.0;
  double wx_rad_s = 0.0, wy_rad_s = 0.0, wz_rad_s = 0.0;
  bool operator==(const PlacedParticle&) const = default;
};

// Packing imported from a CSV `id,type,d_m,x_m,y_m,z_m` (type = 1-based class index), already read
// into values by jobs/ so that a Scene never refers to a file.
struct ImportedPacking {
  std::vector<PlacedParticle> particles;
  std::string source;          // provenance only (file name); not used by the solver
  bool operator==(const ImportedPacking&) const = default;
};

// ---- saved beds (solver/saved_state.h: the file format; Engine::save_state / restore_state) -----

using Triple = std::array<double, 3>;

// A tangential-spring history of a sphere against one wall / deck feature (deck_geometry.h ids).
struct SavedWallContact {
  int feature = 0;
  Triple history{};
  bool operator==(const SavedWallContact&) const = default;
};

// One sphere in engine order (free spheres first, then clump members by body), with everything the
// next step reads: position, velocity, spin, the force and torque of the last evaluation, the
// neighbour-list build position, deck-contact flags and wall histories. Members carry their body's
// id and class; their v/omega are recomputed from the body.
struct SavedSphere {
  int id = 0;
  int size_class = 0;
  int body = -1;               // -1: free sphere, else index into SavedState::bodies
  double radius_m = 0.0;
  Triple x{}, v{}, omega{}, force{}, torque{}, x_build{};
  int on_deck = 0;
  int deck_onsets = 0;
  std::vector<SavedWallContact> walls;
  bool operator==(const SavedSphere&) const = default;
};

// One clump: centre of mass, orientation (unit quaternion w, x, y, z, and its rotation matrix row by
// row as the integrator left it), momentum, angular momentum L (world), last force and torque.
struct SavedBody {
  int id = 0;
  int size_class = 0;
  double diameter_m = 0.0;     // sieve diameter of this particle
  Triple x{}, v{}, angular_momentum{}, omega{}, force{}, torque{};
  std::array<double, 4> q{1.0, 0.0, 0.0, 0.0};
  std::array<double, 9> rot{};
  int on_deck = 0;
  int deck_onsets = 0;
  bool operator==(const SavedBody&) const = default;
};

// A touching sphere pair (indices into SavedState::spheres, i < j) and its tangential spring.
struct SavedPair {
  int i = 0;
  int j = 0;
  Triple history{};
  bool operator==(const SavedPair&) const = default;
};

enum class SavedPhase { settle, vibrate };

// The engine state at the end of a step. phase settle: saved when settling ended (t = 0, blanking
// plate still in the last force evaluation); vibrate: after vibrated step `step` (t = step dt), with
// the class inventory at t = 0 so that a continued run reports the same fractions.
struct SavedState {
  SavedPhase phase = SavedPhase::settle;
  std::int64_t step = 0;
  double t_s = 0.0;
  double dt_s = 0.0;
  double speed_limit_m_s = 0.0;
  double max_overlap_ratio = 0.0;
  std::vector<std::string> class_names;
  std::vector<int> initial_count;          // vibrate phase only
  std::vector<double> initial_mass_kg;     // vibrate phase only
  // The load at t = 0 of each sieve interval of the run that saved the state (RunResult::intervals,
  // class-major); vibrate phase with sieve intervals only.
  std::vector<IntervalSummary> interval_loads;
  int free_spheres = 0;
  std::vector<SavedSphere> spheres;
  std::vector<SavedBody> bodies;
  std::vector<SavedPair> pairs;
  bool operator==(const SavedState&) const = default;
};

// A scene starting from a saved bed. `text` is the state file as read (the canonical scene JSON
// carries it, so the case key covers the bed's content, as with a CSV packing), `state` its
// parsed content; `source` is provenance only.
struct StatePacking {
  std::string text;
  std::string source;
  SavedState state;
  bool operator==(const StatePacking&) const = default;
};

using Packing = std::variant<RandomPacking, ImportedPacking, StatePacking>;

struct Particles {
  std::vector<SizeClass> classes;
  double density_kg_m3 = 2500.0;
  std::optional<double> total_mass_kg;  // required iff any class uses mass_fraction
  Packing packing = RandomPacking{};
  bool operator==(const Particles&) const = default;
};

// ---- material / contact parameters ------------------------------------------------------------

// Contact parameters for one kind of pair (particle-particle or particle-wall): the keys every law
// shares (restitution, friction, rolling) and the parameters of the chosen normal law (one struct per
// law, picked by the keyword `normal_law`; each law derives its per-pair coefficients and contact
// time itself, solver/contact/*_law.h).

// "linear": spring-dashpot (solver/contact/linear_law.h). Users give either a normal stiffness or a
// target collision time; the solver derives k_n and the per-pair damping once:
//   gamma_n = 2 zeta sqrt(k_n m_eff),  zeta = -ln e / sqrt(pi^2 + ln^2 e)
// With `collision_time_s` the stiffness is chosen so that the LIGHTEST pair of this kind (two of the
// smallest particles, or the smallest particle against a wall) has exactly that contact time:
//   k_n = m_eff (pi^2 / t_c^2 + (ln e / t_c)^2).
struct LinearSpringParams {
  static constexpr const char* keyword = "linear";
  std::optional<double> normal_stiffness_n_per_m;  // k_n > 0
  std::optional<double> collision_time_s;          // t_c > 0 (exclusive with the stiffness)
  double tangential_stiffness_ratio = 2.0 / 7.0;   // k_t / k_n
  bool operator==(const LinearSpringParams&) const = default;
};

// "hertz": Hertz-Mindlin (no slip) with Tsuji damping, as LIGGGHTS `model hertz tangential history`
// (solver/contact/hertz_law.h, docs/hertz-mindlin.md). Both bodies of the pair kind are taken to be
// of this material: E* = E / (2 (1 - nu^2)), G* = E / (4 (2 - nu)(1 + nu)).
struct HertzMindlinParams {
  static constexpr const char* keyword = "hertz";
  double youngs_modulus_pa = 0.0;  // E > 0
  double poisson_ratio = 0.25;     // nu in (-1, 0.5]
  bool operator==(const HertzMindlinParams&) const = default;
};

// One alternative per normal law; a new law adds its struct here and its header in solver/contact.
using NormalLawParams = std::variant<LinearSpringParams, HertzMindlinParams>;

struct ContactParams {
  double restitution = 0.5;            // e in (0, 1]
  double friction = 0.5;               // Coulomb sliding coefficient mu >= 0
  double rolling_friction = 0.0;       // constant-directional-torque coefficient mu_r >= 0
  NormalLawParams law = LinearSpringParams{};
  bool operator==(const ContactParams&) const = default;
};

struct Material {
  ContactParams particle_particle;
  ContactParams particle_wall;
  // Clip the normal force at zero (no attraction at the end of a contact). Off by default, as in the
  // G1 reference; with clipping the realised restitution deviates from e at low e
  // (Schwager & Poeschel, Granular Matter 9 (2007) 465).
  bool clip_attractive_normal_force = false;
  bool operator==(const Material&) const = default;
};

// ---- deck ---------------------------------------------------------------------------------------

enum class HoleShape { square, round, slotted };

// Punched plate of given thickness with a square lattice of apertures at pitch a + w, each centred
// in its cell; the cells tile the deck from its centre, so a remainder goes to the rim bars.
// square: holes a x a; round: diameter a; slotted: a (across, y) x slot_length_m (along x).
struct PunchedPlate {
  double aperture_m = 0.0;        // a
  double bar_width_m = 0.0;       // w between neighbouring holes
  HoleShape hole = HoleShape::square;
  double slot_length_m = 0.0;     // only for slotted holes; >= aperture_m
  bool operator==(const PunchedPlate&) const = default;
};

// Woven wire mesh: straight cylindrical wires of diameter w along x and along y at pitch a + w,
// crossing in one plane, wire tops at z = 0.
struct WovenWire {
  double aperture_m = 0.0;
  double wire_diameter_m = 0.0;
  bool operator==(const WovenWire&) const = default;
};

using DeckSurface = std::variant<PunchedPlate, WovenWire>;

struct Deck {
  double length_m = 0.06;          // along x
  double width_m = 0.06;           // along y
  double thickness_m = 1.0e-3;     // plate thickness (woven wire: ignored, the wire diameter counts)
  double inclination_rad = 0.0;    // alpha, deck x axis tilted downwards in +x
  double side_wall_height_m = 0.04;  // side walls from the underside to this height above the top
  DeckSurface surface = PunchedPlate{0.005, 0.001};
  bool operator==(const Deck&) const = default;
};

// ---- motion (prescribed kinematics, deck frame) ------------------------------------------------

// X(t) = A sin(2 pi f t) along (cos beta, 0, sin beta), beta = stroke angle to the deck plane.
struct LinearMotion {
  double frequency_hz = 25.0;
  double amplitude_m = 2.0e-3;
  double stroke_angle_rad = 0.7853981633974483;
  bool operator==(const LinearMotion&) const = default;
};

// X(t) = r (cos(2 pi f t) - 1, 0, sin(2 pi f t)) in the x-z plane (starts at rest position).
struct CircularMotion {
  double frequency_hz = 25.0;
  double radius_m = 1.0e-3;
  bool operator==(const CircularMotion&) const = default;
};

// Ellipse with semi-axes a (major) and b (minor); the major axis at angle beta to the deck plane in
// the x-z plane: X(t) = a (cos wt - 1) e_major + b sin wt e_minor.
struct EllipticalMotion {
  double frequency_hz = 25.0;
  double major_amplitude_m = 2.0e-3;
  double minor_amplitude_m = 1.0e-3;
  double angle_rad = 0.7853981633974483;
  bool operator==(const EllipticalMotion&) const = default;
};

using DeckMotion = std::variant<LinearMotion, CircularMotion, EllipticalMotion>;

// ---- run control ------------------------------------------------------------------------------

struct FixedTimeStep {
  double dt_s = 0.0;
  bool operator==(const FixedTimeStep&) const = default;
};
// dt = fraction * smallest contact time over all pairs the scene can form.
struct ContactTimeFraction {
  double fraction = 0.05;
  bool operator==(const ContactTimeFraction&) const = default;
};
using TimeStep = std::variant<FixedTimeStep, ContactTimeFraction>;

// Time-integration scheme (solver/integrate/integrator.h: one variant alternative per kind, same order;
// JSON `/run/integrator`: the snake_case name). velocity_verlet is the default and the G1 reference.
enum class IntegratorKind { velocity_verlet, forward_euler, symplectic_euler, verlet_corrected, verlet_extrapolated, gear5 };

// "No more model than the scene needs" (jobs/analysis/auto_resolution.h): a request to replace the time step,
// the contact stiffness and the clump resolution by the cheapest setting whose residual curves stay
// within `tolerance_max_abs_delta_r` of the scene as given (max over classes and sample times of
// |R(t) - R_ref(t)|, seed means). Resolved by the jobs layer BEFORE the run, from a stored study sweep
// (`study`, by name) or from a pilot study of `pilot_seeds` seeds over the first `pilot_time_s` of
// vibration (0: min(simulated time, 0.5 s)); solver::run refuses a scene that still carries it.
struct AutoResolution {
  double tolerance_max_abs_delta_r = 0.02;  // (0, 1)
  std::string study;                        // stored study sweep name; empty = pilot study
  int pilot_seeds = 3;                      // 1..16
  double pilot_time_s = 0.0;                // >= 0 s
  bool operator==(const AutoResolution&) const = default;
};

inline constexpr int kMaxThreads = 1024;

struct RunControl {
  double settle_time_s = 0.3;       // deck at rest on a blanking plate at the underside
  double simulated_time_s = 3.0;    // vibrated time after the blanking plate is removed at t = 0
  double output_interval_s = 0.01;  // residual sample spacing (rounded to whole steps)
  TimeStep time_step = ContactTimeFraction{0.05};
  // A time step above the smallest contact time is refused unless explicitly allowed.
  bool allow_unsafe_time_step = false;
  std::uint64_t seed = 1;
  // Verlet skin of the linked-cell neighbour list; default chosen by the solver when absent.
  std::optional<double> neighbor_skin_m;
  // Deletion floor: particles this far below the deck underside are removed from the simulation
  // (they have long been counted as passed).
  double deletion_depth_m = 0.02;
  // Unset: run as given (the default). Set: resolve with jobs::resolve_auto before the run.
  std::optional<AutoResolution> resolution;
  IntegratorKind integrator = IntegratorKind::velocity_verlet;
  // Threads of the run (solver/engine.h; docs/threading.md): every thread count gives bitwise the
  // same result, so this only sets speed. 1..kMaxThreads.
  int threads = 1;
  bool operator==(const RunControl&) const = default;
};

// What a run reports beyond the per-class residuals.
struct OutputSpec {
  // Edges (ascending, > 0) of sieve intervals [e_j, e_j+1): residual mass and count of every class
  // are also reported per interval of the particle (sieve) diameter. Empty: per class only. Every
  // particle diameter must lie inside [front, back).
  std::vector<double> sieve_intervals_m;
  bool operator==(const OutputSpec&) const = default;
};

struct Scene {
  std::string name = "scene";
  Particles particles;
  Material material;
  Deck deck;
  DeckMotion motion = LinearMotion{};
  RunControl run;
  OutputSpec output;
  double gravity_m_s2 = 9.81;
  bool operator==(const Scene&) const = default;
};

}  // namespace sievebench::solver
