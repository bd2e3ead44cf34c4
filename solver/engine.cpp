#include "solver/engine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "solver/integrate/dispatch.h"
#include "solver/shape/shape_properties.h"
#include "solver/size_distribution.h"
#include "solver/time_step.h"

namespace sievebench::solver {

namespace {

// Start of chunk t of T over [0, n): contiguous, ordered, sizes differ by at most one.
int chunk_begin(int n, int T, int t) {
  return static_cast<int>(static_cast<long long>(n) * t / T);
}

// Pairs of the (i, j)-sorted list whose row lies before sphere i.
int pairs_before(const std::vector<PairEntry>& pairs, int i) {
  return static_cast<int>(
      std::lower_bound(pairs.begin(), pairs.end(), i, [](const PairEntry& e, int v) { return e.i < v; }) - pairs.begin());
}

// Bounds first[0..nt] of nt contiguous chunks of about equal work over spheres [0, n): pairs of the
// chunk's rows + kSphereWork per sphere (the walls, the kicks); spheres near the deck and in dense
// regions have longer rows. The work before sphere i, pairs_before(i) + kSphereWork i, grows with
// i: each bound is a binary search. Any split gives the same sums (Engine::compute_forces).
void work_split(const std::vector<PairEntry>& pairs, int n, int nt, std::vector<int>& first) {
  constexpr long long kSphereWork = 4;
  const long long total = static_cast<long long>(pairs.size()) + kSphereWork * n;
  first.assign(static_cast<size_t>(nt) + 1, 0);
  first[static_cast<size_t>(nt)] = n;
  for (int t = 1; t < nt; ++t) {
    const long long target = total * t / nt;
    int lo = first[static_cast<size_t>(t) - 1], hi = n;  // first i with work(i) >= target
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      if (static_cast<long long>(pairs_before(pairs, mid)) + kSphereWork * mid < target) lo = mid + 1;
      else hi = mid;
    }
    first[static_cast<size_t>(t)] = lo;
  }
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace

double default_skin(const Scene& scene) {
  double d_min = scene.particles.classes.empty() ? 0.0 : scene.particles.classes.front().diameter_m;
  for (const auto& c : scene.particles.classes) {
    // Polydisperse classes: their smallest particle (min_m), members scaled alike.
    const double d = std::holds_alternative<SphereShape>(c.shape)
                         ? min_diameter(c)
                         : shape_properties(c.shape, c.diameter_m, scene.particles.density_kg_m3).min_member_diameter_m *
                               (min_diameter(c) / c.diameter_m);
    d_min = std::min(d_min, d);
  }
  return 0.25 * d_min;
}

Engine::Engine(const Scene& scene, const std::vector<PlacedParticle>& particles)
    : material_(derive_material(scene)),
      deck_(make_deck_geometry(scene.deck)),
      motion_(scene.motion) {
  n_classes_ = material_.n_classes;
  const auto& m = scene.material;
  const bool use_friction = m.particle_particle.friction > 0.0 || m.particle_wall.friction > 0.0;
  const bool use_rolling = m.particle_particle.rolling_friction > 0.0 || m.particle_wall.rolling_friction > 0.0;
  std::vector<ContactLaw> laws;
  for (const auto& p : material_.particle_particle)
    laws.push_back(make_contact_law(p, m.clip_attractive_normal_force, use_friction, use_rolling));
  wall_kind0_ = static_cast<int>(laws.size());
  for (const auto& p : material_.particle_wall)
    laws.push_back(make_contact_law(p, m.clip_attractive_normal_force, use_friction, use_rolling));
  normal_laws_ = make_law_table<NormalLaw, MixedLawTable<NormalLaw>>(
      laws, [](const ContactLaw& l) -> const NormalLaw& { return l.normal; });
  tangential_laws_ = make_law_table<TangentialLaw, MixedLawTable<TangentialLaw>>(
      laws, [](const ContactLaw& l) -> const TangentialLaw& { return l.tangential; });
  rolling_laws_ = make_law_table<RollingLaw>(laws, [](const ContactLaw& l) -> const RollingLaw& { return l.rolling; });

  dt_ = resolve_time_step(scene.run, material_.min_contact_time_s);
  integrator_ = make_integrator(scene.run.integrator);
  set_threads(scene.run.threads);
  const double g = scene.gravity_m_s2, alpha = scene.deck.inclination_rad;
  gravity_ = Vec3(g * std::sin(alpha), 0.0, -g * std::cos(alpha));
  half_length_ = 0.5 * scene.deck.length_m;
  half_width_ = 0.5 * scene.deck.width_m;
  depth_ = solver::deck_depth(scene.deck);
  z_pass_ = -depth_ + lowest_underside_offset(motion_);
  skin_ = scene.run.neighbor_skin_m.value_or(default_skin(scene));

  double z_top = 0.0;
  const auto& classes = scene.particles.classes;
  std::vector<ShapeProperties> props;
  bodies_.offsets.resize(classes.size());
  for (size_t k = 0; k < classes.size(); ++k) {
    props.push_back(shape_properties(classes[k].shape, classes[k].diameter_m, scene.particles.density_kg_m3));
    if (!props.back().sphere) bodies_.offsets[k] = props.back().offset_m;
  }
  // Polydisperse classes: every particle has its own diameter d_p; a clump is the class shape scaled
  // by s = d_p / diameter_m (offsets and radii ~ s, mass ~ s^3, inertia ~ s^5).
  for (const auto& p : particles) {
    if (!props[p.size_class].sphere) continue;
    const SizeClass& c = classes[p.size_class];
    if (c.distribution) {
      state_.add(p.id, p.size_class, 0.5 * p.diameter_m, sphere_mass(p.diameter_m, scene.particles.density_kg_m3),
                 Vec3(p.x_m, p.y_m, p.z_m));
    } else {
      state_.add(p.id, p.size_class, 0.5 * c.diameter_m, material_.class_mass_kg[p.size_class], Vec3(p.x_m, p.y_m, p.z_m));
    }
    state_.v.back() = Vec3(p.vx_m_s, p.vy_m_s, p.vz_m_s);
    state_.omega.back() = Vec3(p.wx_rad_s, p.wy_rad_s, p.wz_rad_s);
    z_top = std::max(z_top, p.z_m);
  }
  n_free_ = state_.size();
  for (const auto& p : particles) {
    const ShapeProperties& sp = props[p.size_class];
    if (sp.sphere) continue;
    const int b = bodies_.size();
    const bool scaled = classes[p.size_class].distribution.has_value();
    const double s = scaled ? p.diameter_m / classes[p.size_class].diameter_m : 1.0;
    const double mass = material_.class_mass_kg[p.size_class] * (s * s * s);
    int shape = p.size_class;
    if (scaled) {
      shape = static_cast<int>(bodies_.offsets.size());
      bodies_.offsets.emplace_back();
      for (const Vec3& o : sp.offset_m) bodies_.offsets.back().push_back(s * o);
    }
    const Vec3 centre(p.x_m, p.y_m, p.z_m);
    body_diameter_[p.id] = scaled ? p.diameter_m : classes[p.size_class].diameter_m;
    bodies_.add(p.id, p.size_class, shape, state_.size(), mass, sp.principal_inertia_kg_m2 * (s * s * s * s * s),
                s * sp.bounding_radius_m, centre, Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz), sp.rotor);
    bodies_.v[b] = Vec3(p.vx_m_s, p.vy_m_s, p.vz_m_s);
    if (p.wx_rad_s != 0.0 || p.wy_rad_s != 0.0 || p.wz_rad_s != 0.0) bodies_.set_omega(b, Vec3(p.wx_rad_s, p.wy_rad_s, p.wz_rad_s));
    const Eigen::Matrix3d rot = bodies_.q[b].toRotationMatrix();
    const std::vector<Vec3>& offsets = bodies_.offsets[static_cast<size_t>(shape)];
    for (size_t k = 0; k < offsets.size(); ++k)
      state_.add_member(p.id, p.size_class, b, s * sp.radius_m[k], mass, centre + rot * offsets[k]);
    z_top = std::max(z_top, p.z_m + s * sp.bounding_radius_m);
  }
  const double h = z_top + scene.deck.side_wall_height_m + depth_;
  speed_base_ = peak_deck_speed(motion_) + std::sqrt(2.0 * g * h);
  speed_limit_ = kSpeedLimitFactor * speed_base_;
}

void Engine::set_deck_moving(bool moving, double origin_s) {
  deck_moving_ = moving;
  motion_origin_ = origin_s;
}

DeckKinematics Engine::deck_state() const {
  if (!deck_moving_) return {};
  return kinematics(motion_, t_ - motion_origin_);
}

double Engine::kinetic_energy() const {
  require_flushed("kinetic_energy");
  double ke = 0.0;
  for (int i = 0; i < n_free_; ++i)
    ke += 0.5 * state_.mass[i] * state_.v[i].squaredNorm() +
          0.5 / state_.inv_inertia[i] * state_.omega[i].squaredNorm();
  for (int k = 0; k < bodies_.size(); ++k)
    ke += 0.5 * bodies_.mass[k] * bodies_.v[k].squaredNorm() + 0.5 * bodies_.omega[k].dot(bodies_.L[k]);
  return ke;
}

void Engine::inventory(std::vector<double>& mass_kg, std::vector<int>& count) const {
  require_flushed("inventory");
  mass_kg.assign(static_cast<size_t>(n_classes_), 0.0);
  count.assign(static_cast<size_t>(n_classes_), 0);
  for (int i = 0; i < n_free_; ++i) {
    ++count[state_.size_class[i]];
    mass_kg[state_.size_class[i]] += state_.mass[i];
  }
  for (int k = 0; k < bodies_.size(); ++k) {
    ++count[bodies_.size_class[k]];
    mass_kg[bodies_.size_class[k]] += bodies_.mass[k];
  }
}

void Engine::reset_deck_onsets() {
  for (int i = 0; i < state_.size(); ++i) state_.deck_onsets[i] = state_.on_deck[i] ? 1 : 0;
  for (int k = 0; k < bodies_.size(); ++k) bodies_.deck_onsets[k] = bodies_.on_deck[k] ? 1 : 0;
}

void Engine::sync_members() {
  for (int k = 0; k < bodies_.size(); ++k) {
    bodies_.q[k].normalize();
    bodies_.rot[k] = bodies_.q[k].toRotationMatrix();
    bodies_.omega[k] = bodies_.world_omega(k);
    place_members(bodies_, k, state_, true);
  }
}

void Engine::prepare() {
  flush_removals();
  sync_members();
  double v_max = 0.0;
  for (int i = 0; i < n_free_; ++i) v_max = std::max(v_max, state_.v[i].norm());
  for (int k = 0; k < bodies_.size(); ++k)
    v_max = std::max(v_max, bodies_.v[k].norm() + bodies_.omega[k].norm() * bodies_.bound_radius[k]);
  speed_limit_ = kSpeedLimitFactor * (speed_base_ + v_max);
  rebuild();
  forces();
  std::visit([&](auto& integ) { scheme_start(integ, state_, n_free_, bodies_, dt_); }, integrator_);
}

namespace {
Triple triple(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 vec(const Triple& t) { return Vec3(t[0], t[1], t[2]); }
}  // namespace

SavedState Engine::save_state(SavedPhase phase, std::int64_t step) const {
  require_flushed("save_state");
  SavedState s;
  s.phase = phase;
  s.step = step;
  s.t_s = t_;
  s.dt_s = dt_;
  s.speed_limit_m_s = speed_limit_;
  s.max_overlap_ratio = max_overlap_ratio_;
  s.free_spheres = n_free_;
  for (int i = 0; i < state_.size(); ++i) {
    SavedSphere p;
    p.id = state_.id[i];
    p.size_class = state_.size_class[i];
    p.body = state_.body[i];
    p.radius_m = state_.radius[i];
    p.x = triple(state_.x[i]);
    p.v = triple(state_.v[i]);
    p.omega = triple(state_.omega[i]);
    p.force = triple(state_.force[i]);
    p.torque = triple(state_.torque[i]);
    p.x_build = triple(state_.x_build[i]);
    p.on_deck = state_.on_deck[i];
    p.deck_onsets = state_.deck_onsets[i];
    const WallSlots& w = state_.walls[i];
    for (int k = 0; k < w.n; ++k) p.walls.push_back({w.feature[k], triple(w.history[k])});
    s.spheres.push_back(std::move(p));
  }
  for (int k = 0; k < bodies_.size(); ++k) {
    SavedBody b;
    b.id = bodies_.id[k];
    b.size_class = bodies_.size_class[k];
    b.diameter_m = body_diameter_.at(b.id);
    b.x = triple(bodies_.x[k]);
    b.v = triple(bodies_.v[k]);
    b.angular_momentum = triple(bodies_.L[k]);
    b.omega = triple(bodies_.omega[k]);
    b.force = triple(bodies_.force[k]);
    b.torque = triple(bodies_.torque[k]);
    b.q = {bodies_.q[k].w(), bodies_.q[k].x(), bodies_.q[k].y(), bodies_.q[k].z()};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) b.rot[static_cast<size_t>(3 * r + c)] = bodies_.rot[k](r, c);
    b.on_deck = bodies_.on_deck[k];
    b.deck_onsets = bodies_.deck_onsets[k];
    s.bodies.push_back(b);
  }
  for (const PairEntry& e : neighbors_.pairs())
    if (e.touching || !e.history.isZero(0.0)) s.pairs.push_back({e.i, e.j, triple(e.history)});
  return s;
}

void Engine::restore_state(const SavedState& saved) {
  flush_removals();
  const int n = state_.size(), nb = bodies_.size();
  if (static_cast<int>(saved.spheres.size()) != n || static_cast<int>(saved.bodies.size()) != nb ||
      saved.free_spheres != n_free_)
    throw std::invalid_argument("saved state: sphere or body count does not match the scene's particles");
  // A bed saved after spatial reordering (sort_spheres) lists its free spheres in that engine order:
  // take it, so that the saved pair indices and the summation order carry over.
  {
    std::unordered_map<int, int> index_of_id;
    for (int i = 0; i < n_free_; ++i) index_of_id.emplace(state_.id[i], i);
    std::vector<int> new_to_old(static_cast<size_t>(n));
    bool identity = true;
    for (int i = 0; i < n; ++i) {
      new_to_old[static_cast<size_t>(i)] = i;
      if (i < n_free_) {
        const auto it = index_of_id.find(saved.spheres[static_cast<size_t>(i)].id);
        if (it == index_of_id.end())
          throw std::invalid_argument("saved state: sphere " + std::to_string(i + 1) + " does not match the scene's layout");
        new_to_old[static_cast<size_t>(i)] = it->second;
      }
      identity = identity && new_to_old[static_cast<size_t>(i)] == i;
    }
    if (!identity) state_.permute(new_to_old);
  }
  for (int i = 0; i < n; ++i) {
    const SavedSphere& p = saved.spheres[static_cast<size_t>(i)];
    if (p.id != state_.id[i] || p.body != state_.body[i] || p.size_class != state_.size_class[i])
      throw std::invalid_argument("saved state: sphere " + std::to_string(i + 1) + " does not match the scene's layout");
    state_.x[i] = vec(p.x);
    state_.v[i] = vec(p.v);
    state_.omega[i] = vec(p.omega);
    state_.force[i] = vec(p.force);
    state_.torque[i] = vec(p.torque);
    state_.x_build[i] = vec(p.x_build);
    state_.on_deck[i] = static_cast<std::uint8_t>(p.on_deck);
    state_.deck_onsets[i] = p.deck_onsets;
    WallSlots& w = state_.walls[i];
    w.n = std::min(kMaxWallSlots, static_cast<int>(p.walls.size()));
    state_.has_walls[i] = w.n > 0 ? 1 : 0;
    for (int k = 0; k < w.n; ++k) {
      w.feature[k] = p.walls[static_cast<size_t>(k)].feature;
      w.history[k] = vec(p.walls[static_cast<size_t>(k)].history);
    }
  }
  for (int k = 0; k < nb; ++k) {
    const SavedBody& b = saved.bodies[static_cast<size_t>(k)];
    bodies_.x[k] = vec(b.x);
    bodies_.v[k] = vec(b.v);
    bodies_.L[k] = vec(b.angular_momentum);
    bodies_.omega[k] = vec(b.omega);
    bodies_.force[k] = vec(b.force);
    bodies_.torque[k] = vec(b.torque);
    bodies_.q[k] = Eigen::Quaterniond(b.q[0], b.q[1], b.q[2], b.q[3]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) bodies_.rot[k](r, c) = b.rot[static_cast<size_t>(3 * r + c)];
    bodies_.on_deck[k] = static_cast<std::uint8_t>(b.on_deck);
    bodies_.deck_onsets[k] = b.deck_onsets;
  }
  // Neighbour list of the saved build positions, then the springs of the touching pairs.
  const std::vector<Vec3> x = state_.x;
  state_.x = state_.x_build;
  const int sort_every = sort_every_;
  sort_every_ = 0;  // the saved order is kept for this build
  rebuild();
  sort_every_ = sort_every;
  state_.x = x;
  auto& pairs = neighbors_.pairs();
  size_t at = 0;
  for (const SavedPair& sp : saved.pairs) {
    while (at < pairs.size() && (pairs[at].i < sp.i || (pairs[at].i == sp.i && pairs[at].j < sp.j))) ++at;
    if (at == pairs.size() || pairs[at].i != sp.i || pairs[at].j != sp.j)
      throw std::invalid_argument("saved state: contact pair " + std::to_string(sp.i + 1) + "-" + std::to_string(sp.j + 1) +
                                  " is not within the neighbour skin of its build positions");
    pairs[at].touching = 1;
    pairs[at].history = vec(sp.history);
  }
  t_ = saved.t_s;
  speed_limit_ = saved.speed_limit_m_s;
  max_overlap_ratio_ = saved.max_overlap_ratio;
  std::visit([&](auto& integ) { scheme_start(integ, state_, n_free_, bodies_, dt_); }, integrator_);
}

void Engine::flag(int particle_id, const std::string& cause) {
  if (instability_) return;
  instability_ = Instability{t_, particle_id, cause};
}

void Engine::set_spatial_sort(int every_rebuilds, int min_free_spheres) {
  sort_every_ = std::max(0, every_rebuilds);
  sort_min_ = std::max(0, min_free_spheres);
}

// Stable counting sort of the free spheres by cell key (cy * nx + cx) * nz + cz, cells of edge
// 2 r_max + skin over their bounding box (as NeighborList::build, so one cell's spheres and its
// neighbour cells' are close in memory): a column of cells is contiguous, neighbouring columns are
// nz cells apart. Members stay in place (bodies keep their member ranges).
void Engine::sort_spheres() {
  const int nf = n_free_, n = state_.size();
  if (nf < 2) return;
  const auto& x = state_.x;
  Vec3 lo = x[0], hi = x[0];
  double r_max = 0.0;
  for (int i = 0; i < nf; ++i) {
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
    r_max = std::max(r_max, state_.radius[i]);
  }
  const double cell = 2.0 * r_max + skin_;
  const long long cap = 8LL * nf + 64;
  int dims[3];
  for (int d = 0; d < 3; ++d)
    dims[d] = std::max(1, static_cast<int>(std::min(1.0e6, std::floor((hi[d] - lo[d]) / cell))));
  while (static_cast<long long>(dims[0]) * dims[1] * dims[2] > cap)
    for (int d = 0; d < 3; ++d) dims[d] = std::max(1, dims[d] / 2);
  const int n_cells = dims[0] * dims[1] * dims[2];
  auto coord = [&](int i, int d) {
    return std::min(dims[d] - 1, static_cast<int>((x[i][d] - lo[d]) * (dims[d] / std::max(hi[d] - lo[d], 1e-300))));
  };
  sort_key_.resize(nf);
  sort_count_.assign(n_cells + 1, 0);
  for (int i = 0; i < nf; ++i) {
    sort_key_[i] = (coord(i, 1) * dims[0] + coord(i, 0)) * dims[2] + coord(i, 2);
    ++sort_count_[sort_key_[i] + 1];
  }
  for (int c = 0; c < n_cells; ++c) sort_count_[c + 1] += sort_count_[c];
  new_to_old_.resize(n);
  for (int i = 0; i < nf; ++i) new_to_old_[sort_count_[sort_key_[i]]++] = i;
  bool identity = true;
  for (int i = 0; i < nf && identity; ++i) identity = new_to_old_[i] == i;
  if (identity) return;
  for (int i = nf; i < n; ++i) new_to_old_[i] = i;
  old_to_new_.resize(n);
  for (int k = 0; k < n; ++k) old_to_new_[new_to_old_[k]] = k;
  state_.permute(new_to_old_);
  neighbors_.permute(old_to_new_);
  const Removal reorder{old_to_new_, nf, nullptr};
  std::visit([&](auto& integ) { scheme_compact(integ, reorder); }, integrator_);
  ++sorts_;
}

void Engine::rebuild() {
  flush_removals();
  if (sort_every_ > 0 && n_free_ >= sort_min_ && neighbors_.builds() % sort_every_ == 0) sort_spheres();
  const int nt = threads_, n = state_.size();
  if (nt > 1 && n >= 2 * nt) {
    // Thread t copies the build positions of, builds the rows of, and (index_chunks) sums the
    // forces of the same spheres: chunks of equal work by the current list's rows (the new list's
    // are nearly the same). On a machine whose cores share no cache this keeps a chunk's state and
    // rows in its own core's cache (docs/threading.md).
    work_split(neighbors_.pairs(), n, nt, build_first_);
#pragma omp parallel for num_threads(nt) schedule(static, 1)
    for (int t = 0; t < nt; ++t)
      std::copy(state_.x.begin() + build_first_[t], state_.x.begin() + build_first_[t + 1],
                state_.x_build.begin() + build_first_[t]);
    neighbors_.build(state_.x, state_.radius, state_.size_class, n_classes_, skin_,
                     bodies_.size() > 0 ? &state_.body : nullptr, nt, &build_first_);
    build_split_valid_ = true;
  } else {
    state_.x_build = state_.x;
    neighbors_.build(state_.x, state_.radius, state_.size_class, n_classes_, skin_,
                     bodies_.size() > 0 ? &state_.body : nullptr, nt);
    build_split_valid_ = false;
  }
  need_rebuild_ = false;
  chunks_indexed_ = false;
}

// Removal of the particles below the pass plane z_pass_. Every passed particle is reported in the
// step it passes (removed_, free spheres in their original order, then clumps). Under velocity
// Verlet a passed free sphere is only buried at first: it stays in the arrays, parked at a point of
// its own far above the deck (no contact with any sphere, wall or other buried sphere; docs/threading.md),
// at rest, with zero inverse mass and inertia, so that the drift never moves it and its displacement
// from x_build is zero. The arrays are compacted at the next neighbour build (or when a clump passes,
// or an observer asks: flush_removals()). Until then no index moves, so the order of every live
// sphere's force sum is that of the compacted arrays, and the results are bitwise those of removing
// at once; a removal no longer costs a pass over every per-sphere array and the pair list (on a
// large bed fines pass every few steps, and that pass grew with the bed).
void Engine::remove_passed(double lowest_free_z, const std::vector<KickPart>* parts) {
  const int nb = bodies_.size();
  // The free spheres below the pass plane, in index order: those the threaded kick found in its
  // chunks (the chunks in order; each thread scans its own spheres, so that no other core reads
  // them between two kicks), else a scan of them all when the drift reported one that low.
  passed_.clear();
  if (parts) {
    for (const KickPart& part : *parts) passed_.insert(passed_.end(), part.passed.begin(), part.passed.end());
  } else if (lowest_free_z < z_pass_) {
    for (int i = 0; i < n_free_; ++i)
      if (state_.x[i].z() < z_pass_) passed_.push_back(i);  // buried spheres are far above: never again
  }
  const bool free_passed = !passed_.empty();
  bool body_passed = false;
  for (int k = 0; k < nb && !body_passed; ++k) body_passed = bodies_.x[k].z() < z_pass_;
  if (!free_passed && !body_passed) return;
  const size_t first_removed = removed_.size();
  const bool bury = !body_passed && std::holds_alternative<VelocityVerlet>(integrator_);
  if (!bury) mark_buried();
  for (const int i : passed_) {
    removed_.push_back({state_.id[i], state_.size_class[i], t_, state_.deck_onsets[i], state_.origin[i]});
    if (bury) {
      const Vec3 park(0.0, 0.0, kBuriedZ + kBuriedSpacing * static_cast<double>(buried_.size()));
      state_.x[i] = park;
      state_.x_build[i] = park;
      state_.v[i].setZero();
      state_.omega[i].setZero();
      state_.inv_mass[i] = 0.0;
      state_.inv_inertia[i] = 0.0;
      state_.walls[i].n = 0;
      state_.has_walls[i] = 0;
      state_.on_deck[i] = 0;
      buried_.push_back(i);
    } else {
      old_to_new_[i] = -1;
    }
  }
  // Reported in the original order of the spheres, whatever the spatial reordering did.
  std::sort(removed_.begin() + static_cast<std::ptrdiff_t>(first_removed), removed_.end(),
            [](const RemovedParticle& a, const RemovedParticle& b) { return a.origin < b.origin; });
  if (bury) return;
  if (nb > 0) {
    body_old_to_new_.assign(nb, -1);
    int kept_bodies = 0;
    for (int k = 0; k < nb; ++k) {
      const bool passed = bodies_.x[k].z() < z_pass_;
      if (passed) removed_.push_back({bodies_.id[k], bodies_.size_class[k], t_, bodies_.deck_onsets[k]});
      else body_old_to_new_[k] = kept_bodies++;
      for (int m = 0, i = bodies_.first[k]; m < bodies_.members(k); ++m, ++i) old_to_new_[i] = passed ? -1 : 0;
    }
  }
  compact_marked();
}

void Engine::flush_removals() {
  if (buried_.empty()) return;
  mark_buried();
  if (bodies_.size() > 0) {
    body_old_to_new_.resize(static_cast<size_t>(bodies_.size()));
    std::iota(body_old_to_new_.begin(), body_old_to_new_.end(), 0);
  }
  compact_marked();
}

// Starts a compaction map (compact_marked): every sphere kept (0) but the buried ones (-1).
void Engine::mark_buried() {
  old_to_new_.assign(static_cast<size_t>(state_.size()), 0);
  for (const int d : buried_) old_to_new_[d] = -1;
}

void Engine::require_flushed(const char* what) const {
  if (!buried_.empty())
    throw std::logic_error(std::string("Engine::") + what +
                           ": passed spheres are still buried in the arrays; call flush_removals() first");
}

// Compacts every sphere array, the pair list, the scheme's memory and (with clumps) the bodies:
// old_to_new_ holds -1 for each sphere to drop and 0 for each kept (numbered here, in order);
// with clumps body_old_to_new_ is the map of the bodies (-1: passed).
void Engine::compact_marked() {
  const int n = state_.size(), nb = bodies_.size();
  int kept = 0;
  for (int i = 0; i < n_free_; ++i)
    if (old_to_new_[i] >= 0) old_to_new_[i] = kept++;
  const int free_kept = kept;
  for (int i = n_free_; i < n; ++i)
    if (old_to_new_[i] >= 0) old_to_new_[i] = kept++;
  neighbors_.remove(old_to_new_);
  chunks_indexed_ = false;
  build_split_valid_ = false;
  const Removal removal{old_to_new_, n_free_, nb > 0 ? &body_old_to_new_ : nullptr};
  std::visit([&](auto& integ) { scheme_compact(integ, removal); }, integrator_);
  if (threads_ > 1) {
    const ParticleState::Compaction plan = ParticleState::compaction(old_to_new_);
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
    for (int a = 0; a < ParticleState::kArrays; ++a) state_.compact_array(a, plan);
  } else {
    state_.compact(old_to_new_);
  }
  n_free_ = free_kept;
  buried_.clear();
  if (nb > 0) {
    bodies_.compact(body_old_to_new_, n_free_);
    for (int k = 0; k < bodies_.size(); ++k)
      for (int m = 0, i = bodies_.first[k]; m < bodies_.members(k); ++m, ++i) state_.body[i] = k;
  }
}

std::int64_t Engine::touching_pairs() const {
  std::int64_t n = 0;
  for (const PairEntry& e : neighbors_.pairs()) n += e.touching ? 1 : 0;
  return n;
}

void Engine::step() {
  removed_.clear();
  if (instability_) return;
  const bool clumps = bodies_.size() > 0;
  // Velocity Verlet's sphere kicks in chunks when threaded (per-sphere updates; the max and the first
  // bad index are combined in chunk order: the serial values).
  const bool threaded_kicks = threads_ > 1 && std::holds_alternative<VelocityVerlet>(integrator_);
  // Rebuild criterion. A pair left out of the list was at least r_i + r_j + skin apart at the build
  // and can touch only once |dx_i| + |dx_j| > skin, which is at most the sum of the two largest
  // displacements d1 + d2 from the build positions. Velocity Verlet tracks both (rebuild when
  // d1 + d2 > skin); the other schemes report the largest only (rebuild when 2 d1 > skin). Clump
  // members count as their body's largest member displacement, taken twice (d2 >= it).
  TopTwo top;
  bool top_two = false;
  double max_d2 = 0.0;
  // Velocity Verlet reports the lowest free-sphere height with its drift (remove_passed then scans
  // the positions only when something may have passed); other schemes leave it unknown.
  double lowest_z = -std::numeric_limits<double>::infinity();
  if (threaded_kicks) {
    const int nt = threads_, nf = n_free_;
    kick_parts_.resize(static_cast<size_t>(nt));
    // The chunks of the last force evaluation when they still index the arrays: every thread then
    // kicks the spheres whose forces it summed and will sum next (on a machine whose cores do not
    // share a cache, a sphere handed between threads costs a transfer of its cache lines).
    const bool owned = chunks_indexed_;
#pragma omp parallel for num_threads(nt) schedule(static, 1)
    for (int t = 0; t < nt; ++t) {
      const int a = owned ? std::min(chunk_first_[t], nf) : chunk_begin(nf, nt, t);
      const int b = owned ? std::min(chunk_first_[t + 1], nf) : chunk_begin(nf, nt, t + 1);
      KickPart& part = kick_parts_[static_cast<size_t>(t)];
      first_half_range(state_, a, b, dt_, part.top, part.lowest_z);
      part.passed.clear();
      if (part.lowest_z < z_pass_)
        for (int i = a; i < b; ++i)
          if (state_.x[i].z() < z_pass_) part.passed.push_back(i);
    }
    lowest_z = std::numeric_limits<double>::infinity();
    for (const KickPart& part : kick_parts_) {
      top.merge(part.top);
      lowest_z = part.lowest_z < lowest_z ? part.lowest_z : lowest_z;
    }
    top_two = true;
  } else if (std::holds_alternative<VelocityVerlet>(integrator_)) {
    first_half_range(state_, 0, n_free_, dt_, top, lowest_z);
    top_two = true;
  } else {
    max_d2 = std::visit([&](auto& integ) { return sphere_first_half(integ, state_, n_free_, dt_); }, integrator_);
  }
  if (clumps) {
    const double body_d2 = std::visit([&](auto& integ) { return body_first_half(integ, bodies_, state_, dt_); }, integrator_);
    max_d2 = std::max(max_d2, body_d2);
    top.take(body_d2);
    top.take(body_d2);
  }
  t_ += dt_;
  remove_passed(lowest_z, threaded_kicks ? &kick_parts_ : nullptr);
  const bool moved_out = top_two ? std::sqrt(top.first) + std::sqrt(top.second) > skin_ : max_d2 > 0.25 * skin_ * skin_;
  if (need_rebuild_ || moved_out) rebuild();
  const double limit2 = speed_limit_ * speed_limit_;
  int bad = -1;
  if (threaded_kicks) {
    // The second half-kick of each chunk's free spheres runs in the force region, right after the
    // chunk's forces (compute_forces): one fork-join less per step, and the chunk is still in cache.
    fused_kick_limit2_ = limit2;
    forces();
    fused_kick_limit2_ = -1.0;
    for (const KickPart& part : kick_parts_)
      if (bad < 0) bad = part.bad;
  } else {
    forces();
    bad = std::visit([&](auto& integ) { return sphere_second_half(integ, state_, n_free_, dt_, limit2); },
                     integrator_);
  }
  if (bad >= 0) {
    const double s = std::sqrt(state_.v[bad].squaredNorm() +
                               state_.omega[bad].squaredNorm() * state_.radius[bad] * state_.radius[bad]);
    const bool finite = std::isfinite(s) && state_.x[bad].allFinite();
    flag(state_.id[bad], finite ? "speed " + fmt(s) + " m/s > " + fmt(speed_limit_) + " m/s" : "non-finite state");
  }
  if (clumps) {
    const int bad_body =
        std::visit([&](auto& integ) { return body_second_half(integ, bodies_, state_, dt_, limit2); }, integrator_);
    if (bad_body >= 0) {
      const int k = bad_body;
      const double s = std::sqrt(bodies_.v[k].squaredNorm() +
                                 bodies_.omega[k].squaredNorm() * bodies_.bound_radius[k] * bodies_.bound_radius[k]);
      const bool finite = std::isfinite(s) && bodies_.x[k].allFinite() && bodies_.q[k].coeffs().allFinite();
      flag(bodies_.id[k], finite ? "speed " + fmt(s) + " m/s > " + fmt(speed_limit_) + " m/s" : "non-finite state");
    }
  }
}

void Engine::forces() {
  // Only combinations a scene can form are instantiated: one law's normal and tangential parts (or
  // no friction), or both axes mixed.
  std::visit(
      [&](const auto& n, const auto& t, const auto& r) {
        using N = typename std::decay_t<decltype(n)>::value_type;
        using T = typename std::decay_t<decltype(t)>::value_type;
        if constexpr (laws_compatible<N, T>) compute_forces(n, t, r);
        else throw std::logic_error("Engine: normal and tangential law tables of different laws");
      },
      normal_laws_, tangential_laws_, rolling_laws_);
}

void Engine::set_threads(int n) {
  threads_ = std::max(1, n);
  chunks_indexed_ = false;
  build_split_valid_ = false;
}

// Chunks of the threaded force evaluation (compute_forces, docs/threading.md), rebuilt after every
// neighbour build, removal or reordering and when the thread count changes: chunk t is the spheres
// [chunk_first_[t], chunk_first_[t+1]) and their rows, the pairs [chunk_pair_[t], chunk_pair_[t+1]);
// its cross pairs (j in a later chunk) are cross_pair_[cross_first_[t] .. cross_first_[t+1]).
void Engine::index_chunks() {
  const auto& pairs = neighbors_.pairs();
  const int n = state_.size(), nt = threads_;
  // The split of the last neighbour build while it still indexes the arrays (its rows were built,
  // and their positions copied, by the thread that owns them here), else a new one of this list.
  if (build_split_valid_) chunk_first_ = build_first_;
  else work_split(pairs, n, nt, chunk_first_);
  chunk_pair_.resize(nt + 1);
  cross_first_.assign(nt + 1, 0);
  cross_pair_.clear();
  for (int t = 0; t <= nt; ++t) chunk_pair_[t] = pairs_before(pairs, chunk_first_[t]);
  // Cross pairs of each chunk, in pair order (chunks in parallel, then concatenated).
  cross_parts_.resize(nt);
#pragma omp parallel for num_threads(nt) schedule(static, 1)
  for (int t = 0; t < nt; ++t) {
    std::vector<int>& part = cross_parts_[t].pairs;
    part.clear();
    for (int k = chunk_pair_[t]; k < chunk_pair_[t + 1]; ++k)
      if (pairs[k].j >= chunk_first_[t + 1]) part.push_back(k);
  }
  for (int t = 0; t < nt; ++t) {
    cross_first_[t] = static_cast<int>(cross_pair_.size());
    cross_pair_.insert(cross_pair_.end(), cross_parts_[t].pairs.begin(), cross_parts_[t].pairs.end());
  }
  cross_first_[nt] = static_cast<int>(cross_pair_.size());
  // Incoming cross pairs of every chunk, ordered by j and, for equal j, by pair index (= by i): the
  // serial order in which sphere j meets them. Counting sort by j, stable.
  const int nc = static_cast<int>(cross_pair_.size());
  incoming_first_.assign(n + 1, 0);
  for (int c = 0; c < nc; ++c) ++incoming_first_[pairs[cross_pair_[c]].j + 1];
  for (int i = 0; i < n; ++i) incoming_first_[i + 1] += incoming_first_[i];
  incoming_.resize(nc);
  incoming_fill_.assign(incoming_first_.begin(), incoming_first_.end() - 1);
  for (int c = 0; c < nc; ++c) incoming_[incoming_fill_[pairs[cross_pair_[c]].j]++] = c;
  cross_cf_.resize(nc);
  cross_ratio_.resize(nc);
  cross_hit_.resize(nc);
  chunks_indexed_ = true;
}

// Forces for the current state (docs/threading.md). Sphere i's force is summed in one fixed order,
// whatever the thread count: gravity, then its pairs (k, i), k < i, by k, then its own row (i, j)
// by j (the pair list is sorted by (i, j), so every pair (k, i) lies in an earlier row), then its
// deck, side-wall and blanking-plate contacts. One thread: one pass over the pair list, then one
// over the spheres. N threads: the spheres are cut into N contiguous chunks, and chunk t owns the
// rows of its spheres. The pairs reaching from chunk t into a later chunk (cross pairs) are evaluated
// first and their forces kept (pass 1); each chunk then starts its spheres with the cross forces from
// earlier chunks, all of smaller k and ordered by k, runs its rows, then its walls (pass 2). The sums
// are therefore the serial ones, bit for bit; each pair touches only its own history, each chunk
// writes only its own spheres. Bodies then sum their members (pass 3). The worst overlap is reduced
// per chunk, pairs and walls apart, and combined in chunk order, pairs before walls: the value and
// the first sphere of the serial scan (pairs in list order, then walls in sphere order).
// `flatten`: every call in the loops is inlined (contact geometry, laws, Eigen kernels), so that
// their speed does not depend on GCC's per-unit inlining budget, which the other law instantiations
// in this file would otherwise exhaust (docs/threading.md).
template <class N, class T, class R>
__attribute__((flatten)) void Engine::compute_forces(const std::vector<N>& normal, const std::vector<T>& tangential,
                                                     const std::vector<R>& rolling) {
  ParticleState& p = state_;
  const int n = p.size();
  const int nt = threads_;
  WorstOverlap worst{max_overlap_ratio_, -1};

  // The three bodies below are forced inline at both call sites (serial and threaded): left to GCC,
  // a lambda called twice goes out of line and takes the Eigen kernels of the contact law with it.
  // Contact of pair e for the current state: updates its history and touching flag; false when apart.
  auto pair_contact = [&](PairEntry& e, ContactForce& cf, double& ratio) __attribute__((always_inline)) {
    const int i = e.i, j = e.j;
    const Vec3 d = p.x[i] - p.x[j];
    const double rs = p.radius[i] + p.radius[j];
    const double d2 = d.squaredNorm();
    if (!(d2 < rs * rs)) {
      if (e.touching) {
        e.touching = 0;
        e.history.setZero();
      }
      return false;
    }
    const double dist = std::sqrt(d2);
    const ContactPoint cp{dist > 0.0 ? Vec3(d / dist) : Vec3(Vec3::UnitZ()), rs - dist};
    const ContactGeometry g = sphere_sphere_geometry(cp, p.x[i], p.radius[i], p.v[i], p.omega[i], p.radius[j], p.v[j],
                                                     p.omega[j], material_.particle_particle[e.kind].m_eff);
    e.touching = 1;
    cf = contact_force(normal[e.kind], tangential[e.kind], rolling[e.kind], g, dt_, e.history);
    ratio = cp.overlap / (2.0 * std::min(p.radius[i], p.radius[j]));
    return true;
  };

  const DeckKinematics dk = deck_state();
  const Vec3 X = dk.displacement, V = dk.velocity;
  // Deck, side-wall and blanking-plate contacts of sphere i, added to its force and torque; fc is
  // scratch of kMaxDeckContacts + 5 entries owned by the caller (one per thread), so that the loop
  // over spheres does not construct the array for every sphere.
  auto wall_contacts = [&](int i, WorstOverlap& w, FeatureContact* fc) __attribute__((always_inline)) {
    const Vec3 rel = p.x[i] - X;
    const double r = p.radius[i];
    int m = 0;
    bool deck_touch = false;
    if (rel.z() - r < 0.0 && rel.z() + r > -depth_) {
      m = collide_sphere_deck(deck_, rel, r, fc);
      deck_touch = m > 0;
    }
    if (std::abs(rel.x()) > half_length_ - r || std::abs(rel.y()) > half_width_ - r)
      m += collide_sphere_side_walls(half_length_, half_width_, depth_, rel, r, fc + m);
    if (blanking_) {
      const double o = r - (rel.z() + depth_);
      if (o > 0.0) fc[m++] = {kBlankingPlate, {Vec3::UnitZ(), o}};
    }
    if (m == 0) {
      // Stores only where something changes: most spheres touch no wall, and an unconditional
      // store would dirty (and write back) a cache line per sphere and step.
      if (p.has_walls[i] != 0) {
        p.walls[i].n = 0;
        p.has_walls[i] = 0;
      }
      if (p.on_deck[i] != 0) p.on_deck[i] = 0;
      return;
    }
    WallSlots& ws = p.walls[i];
    if (deck_touch && !p.on_deck[i]) ++p.deck_onsets[i];
    p.on_deck[i] = deck_touch ? 1 : 0;

    // History: exact feature match first; a new deck-surface contact then inherits the spring of a
    // deck-surface contact that just ended (a sphere rolling from the top face onto a rim edge keeps
    // its tangential spring: both belong to the same rigid deck).
    int match[kMaxDeckContacts + 5];
    bool used[kMaxWallSlots] = {};
    for (int c = 0; c < m; ++c) {
      match[c] = -1;
      for (int s = 0; s < ws.n; ++s)
        if (ws.feature[s] == fc[c].feature) {
          match[c] = s;
          used[s] = true;
          break;
        }
    }
    for (int c = 0; c < m; ++c) {
      if (match[c] >= 0 || !is_deck_surface_feature(fc[c].feature)) continue;
      for (int s = 0; s < ws.n; ++s)
        if (!used[s] && is_deck_surface_feature(ws.feature[s])) {
          match[c] = s;
          used[s] = true;
          break;
        }
    }
    // The new slots, gathered apart (a later contact may still read an old slot) and uninitialised
    // (a WallSlots value would be zeroed, 228 bytes, for every touching sphere and step).
    int next_n = 0;
    int next_feature[kMaxWallSlots];
    Vec3 next_history[kMaxWallSlots];
    const R& roll = rolling[wall_kind0_ + p.size_class[i]];
    const N& norm = normal[wall_kind0_ + p.size_class[i]];
    const T& tang = tangential[wall_kind0_ + p.size_class[i]];
    for (int c = 0; c < m; ++c) {
      Vec3 hist = match[c] >= 0 ? ws.history[match[c]] : Vec3::Zero();
      const ContactGeometry g = sphere_wall_geometry(fc[c].contact, p.x[i], r, p.v[i], p.omega[i], V, p.mass[i]);
      const ContactForce cf = contact_force(norm, tang, roll, g, dt_, hist);
      p.force[i] += cf.force;
      p.torque[i] += cf.torque_i;
      if (next_n < kMaxWallSlots) {
        next_feature[next_n] = fc[c].feature;
        next_history[next_n] = hist;
        ++next_n;
      }
      w.take(fc[c].contact.overlap / (2.0 * r), i);
    }
    // Back into the sphere's slots: the used ones only (a whole WallSlots is 228 bytes).
    ws.n = next_n;
    p.has_walls[i] = next_n > 0 ? 1 : 0;
    for (int s = 0; s < next_n; ++s) {
      ws.feature[s] = next_feature[s];
      ws.history[s] = next_history[s];
    }
  };

  // Clumps: member forces summed into the body; torque about the centre of mass,
  //   T = sum_i [(x_i - X) x F_i + T_i],
  // with T_i the member's torque about its own centre from the contact forces at the contact points
  // (lever r_i - delta/2 along -n), so that sum = sum_c (x_c - X) x F_c + rolling torques.
  auto body_forces = [&](int k) __attribute__((always_inline)) {
    Vec3 f = bodies_.mass[k] * gravity_, t = Vec3::Zero();
    bool on = false;
    for (int m = 0, i = bodies_.first[k]; m < bodies_.members(k); ++m, ++i) {
      f += p.force[i];
      t += (p.x[i] - bodies_.x[k]).cross(p.force[i]) + p.torque[i];
      on = on || p.on_deck[i];
    }
    bodies_.force[k] = f;
    bodies_.torque[k] = t;
    if (on && !bodies_.on_deck[k]) ++bodies_.deck_onsets[k];
    bodies_.on_deck[k] = on ? 1 : 0;
  };

  auto& pairs = neighbors_.pairs();
  // Pass 2 of one chunk: spheres [a, b) and their rows, pairs [k, k_end); cross pairs [c, c_end) of
  // these rows (already evaluated) and the incoming cross pairs of these spheres (incoming_first_).
  // The rows first, then the walls: each sphere's pair sum is complete before its walls are added.
  auto chunk_forces = [&](int a, int b, int k, int k_end, int c, int c_end, WorstOverlap& wp_out, WorstOverlap& ww_out,
                          FeatureContact* fc) __attribute__((always_inline)) {
    // Local copies: the results live in memory that the force stores (doubles) could alias.
    WorstOverlap wp = wp_out, ww = ww_out;
    // Raw pointers held in registers (the closure's references would be reloaded after every store).
    Vec3* const force = p.force.data();
    Vec3* const torque = p.torque.data();
    PairEntry* const pl = pairs.data();
    const ContactForce* const ccf = cross_cf_.data();
    const std::uint8_t* const hit = cross_hit_.data();
    for (int i = a; i < b; ++i) {
      Vec3 f = i < n_free_ ? Vec3(p.mass[i] * gravity_) : Vec3(Vec3::Zero());
      Vec3 tq = Vec3::Zero();
      for (int q = incoming_first_[i]; q < incoming_first_[i + 1]; ++q) {
        const int x = incoming_[q];
        if (!hit[x]) continue;
        f -= ccf[x].force;
        tq += ccf[x].torque_j;
      }
      force[i] = f;
      torque[i] = tq;
    }
    int next = c < c_end ? cross_pair_[c] : k_end;
    for (; k < k_end; ++k) {
      PairEntry& e = pl[k];
      if (k == next) {
        if (hit[c]) {
          force[e.i] += ccf[c].force;
          torque[e.i] += ccf[c].torque_i;
          wp.take(cross_ratio_[c], e.i);
        }
        ++c;
        next = c < c_end ? cross_pair_[c] : k_end;
        continue;
      }
      ContactForce cf;
      double ratio = 0.0;
      if (!pair_contact(e, cf, ratio)) continue;
      force[e.i] += cf.force;
      force[e.j] -= cf.force;
      torque[e.i] += cf.torque_i;
      torque[e.j] += cf.torque_j;
      wp.take(ratio, e.i);
    }
    for (int i = a; i < b; ++i) wall_contacts(i, ww, fc);
    wp_out = wp;
    ww_out = ww;
  };

  if (nt == 1) {
    // One chunk: the same sums in the same order, as one pass over the pair list and one over the
    // spheres, without the chunk loop's cross-pair bookkeeping (a row-by-row variant of this loop,
    // walls after each row, was 8-10 % slower on G1).
    for (int i = 0; i < n_free_; ++i) {
      p.force[i] = p.mass[i] * gravity_;
      p.torque[i].setZero();
    }
    for (int i = n_free_; i < n; ++i) {
      p.force[i].setZero();
      p.torque[i].setZero();
    }
    for (PairEntry& e : pairs) {
      ContactForce cf;
      double ratio = 0.0;
      if (!pair_contact(e, cf, ratio)) continue;
      p.force[e.i] += cf.force;
      p.force[e.j] -= cf.force;
      p.torque[e.i] += cf.torque_i;
      p.torque[e.j] += cf.torque_j;
      worst.take(ratio, e.i);
    }
    FeatureContact fc[kMaxDeckContacts + 5];
    for (int i = 0; i < n; ++i) wall_contacts(i, worst, fc);
    for (int k = 0; k < bodies_.size(); ++k) body_forces(k);
  } else {
    // The threaded passes as a function of their own (noinline): inlined here, they would double the
    // size of this function and GCC would stop inlining the contact kernels into the serial loop.
    [&]() __attribute__((noinline)) {
      if (!chunks_indexed_) index_chunks();
      worst_parts_.assign(2 * nt, WorstOverlap{max_overlap_ratio_, -1});
      kick_parts_.resize(static_cast<size_t>(nt));
      for (KickPart& part : kick_parts_) part.bad = -1;
      const int nb = bodies_.size();
#pragma omp parallel num_threads(nt)
      {
        // Cross pairs are independent of each other (own history, own result slot): split evenly.
#pragma omp for schedule(static)
        for (int x = 0; x < cross_first_[nt]; ++x)
          cross_hit_[x] = pair_contact(pairs[cross_pair_[x]], cross_cf_[x], cross_ratio_[x]) ? 1 : 0;
#pragma omp for schedule(static, 1)
        for (int t = 0; t < nt; ++t) {
          FeatureContact fc[kMaxDeckContacts + 5];
          chunk_forces(chunk_first_[t], chunk_first_[t + 1], chunk_pair_[t], chunk_pair_[t + 1], cross_first_[t],
                       cross_first_[t + 1], worst_parts_[t], worst_parts_[nt + t], fc);
          // Velocity Verlet's second half-kick of the chunk's free spheres (Engine::step): no other
          // chunk reads their velocities in this pass (in-chunk pairs only, cross forces are kept).
          if (fused_kick_limit2_ >= 0.0)
            kick_parts_[static_cast<size_t>(t)].bad = second_half_range(p, chunk_first_[t], std::min(chunk_first_[t + 1], n_free_), dt_,
                                             fused_kick_limit2_);
        }
#pragma omp for schedule(static)
        for (int k = 0; k < nb; ++k) body_forces(k);
      }
      for (const WorstOverlap& w : worst_parts_)
        if (w.index >= 0) worst.take(w.ratio, w.index);
    }();
  }
  if (worst.index >= 0) {
    max_overlap_ratio_ = worst.ratio;
    if (2.0 * worst.ratio > kUnstableOverlapRatio && !instability_)
      flag(p.id[worst.index], "overlap " + fmt(2.0 * worst.ratio) + " of radius > " + fmt(kUnstableOverlapRatio));
  }
}

}  // namespace sievebench::solver
