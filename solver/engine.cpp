#include "solver/engine.h"

#include <algorithm>
#include <cmath>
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
  double ke = 0.0;
  for (int i = 0; i < n_free_; ++i)
    ke += 0.5 * state_.mass[i] * state_.v[i].squaredNorm() +
          0.5 / state_.inv_inertia[i] * state_.omega[i].squaredNorm();
  for (int k = 0; k < bodies_.size(); ++k)
    ke += 0.5 * bodies_.mass[k] * bodies_.v[k].squaredNorm() + 0.5 * bodies_.omega[k].dot(bodies_.L[k]);
  return ke;
}

void Engine::inventory(std::vector<double>& mass_kg, std::vector<int>& count) const {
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
  if (sort_every_ > 0 && n_free_ >= sort_min_ && neighbors_.builds() % sort_every_ == 0) sort_spheres();
  state_.x_build = state_.x;
  neighbors_.build(state_.x, state_.radius, state_.size_class, n_classes_, skin_,
                   bodies_.size() > 0 ? &state_.body : nullptr);
  need_rebuild_ = false;
  pairs_indexed_ = false;
}

void Engine::remove_passed() {
  const int n = state_.size(), nb = bodies_.size();
  bool any = false;
  for (int i = 0; i < n_free_ && !any; ++i) any = state_.x[i].z() < z_pass_;
  for (int k = 0; k < nb && !any; ++k) any = bodies_.x[k].z() < z_pass_;
  if (!any) return;
  old_to_new_.assign(n, -1);
  int kept = 0;
  const size_t first_removed = removed_.size();
  for (int i = 0; i < n_free_; ++i) {
    if (state_.x[i].z() < z_pass_) {
      removed_.push_back({state_.id[i], state_.size_class[i], t_, state_.deck_onsets[i], state_.origin[i]});
    } else {
      old_to_new_[i] = kept++;
    }
  }
  // Reported in the original order of the spheres, whatever the spatial reordering did.
  std::sort(removed_.begin() + static_cast<std::ptrdiff_t>(first_removed), removed_.end(),
            [](const RemovedParticle& a, const RemovedParticle& b) { return a.origin < b.origin; });
  const int free_kept = kept;
  if (nb > 0) {
    body_old_to_new_.assign(nb, -1);
    int kept_bodies = 0;
    for (int k = 0; k < nb; ++k) {
      if (bodies_.x[k].z() < z_pass_) {
        removed_.push_back({bodies_.id[k], bodies_.size_class[k], t_, bodies_.deck_onsets[k]});
        continue;
      }
      body_old_to_new_[k] = kept_bodies++;
      for (int m = 0, i = bodies_.first[k]; m < bodies_.members(k); ++m, ++i) old_to_new_[i] = kept++;
    }
  }
  neighbors_.remove(old_to_new_);
  pairs_indexed_ = false;
  const Removal removal{old_to_new_, n_free_, nb > 0 ? &body_old_to_new_ : nullptr};
  std::visit([&](auto& integ) { scheme_compact(integ, removal); }, integrator_);
  state_.compact(old_to_new_);
  n_free_ = free_kept;
  if (nb > 0) {
    bodies_.compact(body_old_to_new_, n_free_);
    for (int k = 0; k < bodies_.size(); ++k)
      for (int m = 0, i = bodies_.first[k]; m < bodies_.members(k); ++m, ++i) state_.body[i] = k;
  }
}

void Engine::step() {
  removed_.clear();
  if (instability_) return;
  const bool clumps = bodies_.size() > 0;
  // Velocity Verlet's sphere kicks in chunks when threaded (per-sphere updates; the max and the first
  // bad index are combined in chunk order: the serial values).
  const bool threaded_kicks = threads_ > 1 && std::holds_alternative<VelocityVerlet>(integrator_);
  double max_d2 = 0.0;
  if (threaded_kicks) {
    const int nt = threads_, nf = n_free_;
    kick_max_.assign(nt, 0.0);
#pragma omp parallel for num_threads(nt) schedule(static, 1)
    for (int t = 0; t < nt; ++t)
      kick_max_[t] = first_half_range(state_, chunk_begin(nf, nt, t), chunk_begin(nf, nt, t + 1), dt_);
    for (const double d2 : kick_max_) max_d2 = d2 > max_d2 ? d2 : max_d2;
  } else {
    max_d2 = std::visit([&](auto& integ) { return sphere_first_half(integ, state_, n_free_, dt_); }, integrator_);
  }
  if (clumps)
    max_d2 = std::max(max_d2, std::visit([&](auto& integ) { return body_first_half(integ, bodies_, state_, dt_); },
                                         integrator_));
  t_ += dt_;
  remove_passed();
  if (need_rebuild_ || max_d2 > 0.25 * skin_ * skin_) rebuild();
  forces();
  const double limit2 = speed_limit_ * speed_limit_;
  int bad = -1;
  if (threaded_kicks) {
    const int nt = threads_, nf = n_free_;
    kick_bad_.assign(nt, -1);
#pragma omp parallel for num_threads(nt) schedule(static, 1)
    for (int t = 0; t < nt; ++t)
      kick_bad_[t] = second_half_range(state_, chunk_begin(nf, nt, t), chunk_begin(nf, nt, t + 1), dt_, limit2);
    for (const int b : kick_bad_)
      if (bad < 0) bad = b;
  } else {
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

void Engine::set_threads(int n) { threads_ = std::max(1, n); }

// Pair lists per sphere for the threaded gather: pairs (i, .) are the rows of the sorted pair list,
// pairs (., j) are listed per j in pair-list order (a counting sort by j).
void Engine::index_pairs() {
  const auto& pairs = neighbors_.pairs();
  const int n = state_.size(), np = static_cast<int>(pairs.size());
  row_start_.assign(n + 1, 0);
  col_start_.assign(n + 1, 0);
  for (const PairEntry& e : pairs) {
    ++row_start_[e.i + 1];
    ++col_start_[e.j + 1];
  }
  for (int i = 0; i < n; ++i) {
    row_start_[i + 1] += row_start_[i];
    col_start_[i + 1] += col_start_[i];
  }
  col_pairs_.resize(np);
  col_fill_.assign(col_start_.begin(), col_start_.end() - 1);
  for (int k = 0; k < np; ++k) col_pairs_[col_fill_[pairs[k].j]++] = k;
  pairs_indexed_ = true;
}

// Forces for the current state. Serial (threads_ == 1) the pair loop accumulates into both spheres
// as it goes. Threaded (docs/threading.md) it runs in three passes whose result is bitwise the
// serial one for every thread count: (1) pair forces into pair_cf_ (pairs split in contiguous chunks;
// each pair touches only its own history); (2) per sphere, the sum over its pairs in exactly the
// serial order -- the pairs (k, i), k < i, by k (all precede the row of i in the sorted list), then
// the row (i, j) by j -- followed by its walls; (3) per body, its members. The worst overlap is
// reduced per chunk and combined in chunk order, pairs before walls, as the serial scan meets them.
// `flatten`: every call in the serial loop is inlined (contact geometry, laws, Eigen kernels), so
// that its speed does not depend on GCC's per-unit inlining budget, which the other law
// instantiations and the threaded passes in this file would otherwise exhaust (docs/threading.md).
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
    WallSlots& ws = p.walls[i];
    if (m == 0) {
      ws.n = 0;
      p.on_deck[i] = 0;
      return;
    }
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
    WallSlots next;
    const R& roll = rolling[wall_kind0_ + p.size_class[i]];
    const N& norm = normal[wall_kind0_ + p.size_class[i]];
    const T& tang = tangential[wall_kind0_ + p.size_class[i]];
    for (int c = 0; c < m; ++c) {
      Vec3 hist = match[c] >= 0 ? ws.history[match[c]] : Vec3::Zero();
      const ContactGeometry g = sphere_wall_geometry(fc[c].contact, p.x[i], r, p.v[i], p.omega[i], V, p.mass[i]);
      const ContactForce cf = contact_force(norm, tang, roll, g, dt_, hist);
      p.force[i] += cf.force;
      p.torque[i] += cf.torque_i;
      if (next.n < kMaxWallSlots) {
        next.feature[next.n] = fc[c].feature;
        next.history[next.n] = hist;
        ++next.n;
      }
      w.take(fc[c].contact.overlap / (2.0 * r), i);
    }
    ws = next;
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
  // The threaded passes as a function of their own (noinline): inlined here, they would double the
  // size of this function and GCC would stop inlining the contact kernels into the serial loop
  // (G1 single-thread 1.5x slower, BENCHMARKS.md "Large scenes and threads").
  auto threaded = [&]() __attribute__((noinline)) {
    if (!pairs_indexed_) index_pairs();
    const int np = static_cast<int>(pairs.size());
    pair_cf_.resize(np);
    worst_parts_.assign(2 * nt, WorstOverlap{max_overlap_ratio_, -1});
#pragma omp parallel for num_threads(nt) schedule(static, 1)
    for (int t = 0; t < nt; ++t) {
      WorstOverlap w{max_overlap_ratio_, -1};
      for (int k = chunk_begin(np, nt, t), end = chunk_begin(np, nt, t + 1); k < end; ++k) {
        double ratio = 0.0;
        if (pair_contact(pairs[k], pair_cf_[k], ratio)) w.take(ratio, pairs[k].i);
      }
      worst_parts_[t] = w;
    }
#pragma omp parallel for num_threads(nt) schedule(static, 1)
    for (int t = 0; t < nt; ++t) {
      WorstOverlap w{max_overlap_ratio_, -1};
      FeatureContact fc[kMaxDeckContacts + 5];
      for (int i = chunk_begin(n, nt, t), end = chunk_begin(n, nt, t + 1); i < end; ++i) {
        Vec3 f = i < n_free_ ? Vec3(p.mass[i] * gravity_) : Vec3(Vec3::Zero());
        Vec3 tq = Vec3::Zero();
        for (int c = col_start_[i]; c < col_start_[i + 1]; ++c) {
          const int k = col_pairs_[c];
          if (!pairs[k].touching) continue;
          f -= pair_cf_[k].force;
          tq += pair_cf_[k].torque_j;
        }
        for (int k = row_start_[i]; k < row_start_[i + 1]; ++k) {
          if (!pairs[k].touching) continue;
          f += pair_cf_[k].force;
          tq += pair_cf_[k].torque_i;
        }
        p.force[i] = f;
        p.torque[i] = tq;
        wall_contacts(i, w, fc);
      }
      worst_parts_[nt + t] = w;
    }
    const int nb = bodies_.size();
#pragma omp parallel for num_threads(nt) schedule(static)
    for (int k = 0; k < nb; ++k) body_forces(k);
    for (const WorstOverlap& w : worst_parts_)
      if (w.index >= 0) worst.take(w.ratio, w.index);
  };

  if (nt == 1) {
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
    threaded();
  }
  if (worst.index >= 0) {
    max_overlap_ratio_ = worst.ratio;
    if (2.0 * worst.ratio > kUnstableOverlapRatio && !instability_)
      flag(p.id[worst.index], "overlap " + fmt(2.0 * worst.ratio) + " of radius > " + fmt(kUnstableOverlapRatio));
  }
}

}  // namespace sievebench::solver
