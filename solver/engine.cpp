#include "solver/engine.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "solver/integrate/dispatch.h"
#include "solver/shape/shape_properties.h"
#include "solver/time_step.h"

namespace sievebench::solver {

namespace {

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
    const double d = std::holds_alternative<SphereShape>(c.shape)
                         ? c.diameter_m
                         : shape_properties(c.shape, c.diameter_m, scene.particles.density_kg_m3).min_member_diameter_m;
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
  for (const auto& p : particles) {
    if (!props[p.size_class].sphere) continue;
    const double d = classes[p.size_class].diameter_m;
    state_.add(p.id, p.size_class, 0.5 * d, material_.class_mass_kg[p.size_class], Vec3(p.x_m, p.y_m, p.z_m));
    z_top = std::max(z_top, p.z_m);
  }
  n_free_ = state_.size();
  for (const auto& p : particles) {
    const ShapeProperties& sp = props[p.size_class];
    if (sp.sphere) continue;
    const int b = bodies_.size();
    const double mass = material_.class_mass_kg[p.size_class];
    const Vec3 centre(p.x_m, p.y_m, p.z_m);
    bodies_.add(p.id, p.size_class, p.size_class, state_.size(), mass, sp.principal_inertia_kg_m2, sp.bounding_radius_m,
                centre, Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz), sp.rotor);
    const Eigen::Matrix3d rot = bodies_.q[b].toRotationMatrix();
    for (size_t k = 0; k < sp.offset_m.size(); ++k)
      state_.add_member(p.id, p.size_class, b, sp.radius_m[k], mass, centre + rot * sp.offset_m[k]);
    z_top = std::max(z_top, p.z_m + sp.bounding_radius_m);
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

void Engine::flag(int particle_id, const std::string& cause) {
  if (instability_) return;
  instability_ = Instability{t_, particle_id, cause};
}

void Engine::rebuild() {
  state_.x_build = state_.x;
  neighbors_.build(state_.x, state_.radius, state_.size_class, n_classes_, skin_,
                   bodies_.size() > 0 ? &state_.body : nullptr);
  need_rebuild_ = false;
}

void Engine::remove_passed() {
  const int n = state_.size(), nb = bodies_.size();
  bool any = false;
  for (int i = 0; i < n_free_ && !any; ++i) any = state_.x[i].z() < z_pass_;
  for (int k = 0; k < nb && !any; ++k) any = bodies_.x[k].z() < z_pass_;
  if (!any) return;
  old_to_new_.assign(n, -1);
  int kept = 0;
  for (int i = 0; i < n_free_; ++i) {
    if (state_.x[i].z() < z_pass_) {
      removed_.push_back({state_.id[i], state_.size_class[i], t_, state_.deck_onsets[i]});
    } else {
      old_to_new_[i] = kept++;
    }
  }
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
  double max_d2 = std::visit([&](auto& integ) { return sphere_first_half(integ, state_, n_free_, dt_); }, integrator_);
  if (clumps)
    max_d2 = std::max(max_d2, std::visit([&](auto& integ) { return body_first_half(integ, bodies_, state_, dt_); },
                                         integrator_));
  t_ += dt_;
  remove_passed();
  if (need_rebuild_ || max_d2 > 0.25 * skin_ * skin_) rebuild();
  forces();
  const double limit2 = speed_limit_ * speed_limit_;
  const int bad =
      std::visit([&](auto& integ) { return sphere_second_half(integ, state_, n_free_, dt_, limit2); }, integrator_);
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

template <class N, class T, class R>
void Engine::compute_forces(const std::vector<N>& normal, const std::vector<T>& tangential,
                            const std::vector<R>& rolling) {
  ParticleState& p = state_;
  const int n = p.size();
  for (int i = 0; i < n_free_; ++i) {
    p.force[i] = p.mass[i] * gravity_;
    p.torque[i].setZero();
  }
  for (int i = n_free_; i < n; ++i) {
    p.force[i].setZero();
    p.torque[i].setZero();
  }
  double worst = max_overlap_ratio_;
  int worst_index = -1;

  for (PairEntry& e : neighbors_.pairs()) {
    const int i = e.i, j = e.j;
    const Vec3 d = p.x[i] - p.x[j];
    const double rs = p.radius[i] + p.radius[j];
    const double d2 = d.squaredNorm();
    if (!(d2 < rs * rs)) {
      if (e.touching) {
        e.touching = 0;
        e.history.setZero();
      }
      continue;
    }
    const double dist = std::sqrt(d2);
    const ContactPoint cp{dist > 0.0 ? Vec3(d / dist) : Vec3(Vec3::UnitZ()), rs - dist};
    const ContactGeometry g = sphere_sphere_geometry(cp, p.x[i], p.radius[i], p.v[i], p.omega[i], p.radius[j], p.v[j],
                                                     p.omega[j], material_.particle_particle[e.kind].m_eff);
    e.touching = 1;
    const ContactForce cf = contact_force(normal[e.kind], tangential[e.kind], rolling[e.kind], g, dt_, e.history);
    p.force[i] += cf.force;
    p.force[j] -= cf.force;
    p.torque[i] += cf.torque_i;
    p.torque[j] += cf.torque_j;
    const double ratio = cp.overlap / (2.0 * std::min(p.radius[i], p.radius[j]));
    if (ratio > worst) {
      worst = ratio;
      worst_index = i;
    }
  }

  const DeckKinematics dk = deck_state();
  const Vec3 X = dk.displacement, V = dk.velocity;
  FeatureContact fc[kMaxDeckContacts + 5];
  for (int i = 0; i < n; ++i) {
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
      continue;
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
      const double ratio = fc[c].contact.overlap / (2.0 * r);
      if (ratio > worst) {
        worst = ratio;
        worst_index = i;
      }
    }
    ws = next;
  }
  // Clumps: member forces summed into the body; torque about the centre of mass,
  //   T = sum_i [(x_i - X) x F_i + T_i],
  // with T_i the member's torque about its own centre from the contact forces at the contact points
  // (lever r_i - delta/2 along -n), so that sum = sum_c (x_c - X) x F_c + rolling torques.
  for (int k = 0; k < bodies_.size(); ++k) {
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
  }
  if (worst_index >= 0) {
    max_overlap_ratio_ = worst;
    if (2.0 * worst > kUnstableOverlapRatio && !instability_)
      flag(p.id[worst_index], "overlap " + fmt(2.0 * worst) + " of radius > " + fmt(kUnstableOverlapRatio));
  }
}

}  // namespace sievebench::solver
