#include "solver/simulation.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <ctime>
#include <unordered_map>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/shape/shape_properties.h"
#include "solver/time_step.h"

namespace sievebench::solver {

namespace {

class Stopwatch {
 public:
  Stopwatch() : wall0_(std::chrono::steady_clock::now()), cpu0_(std::clock()) {}
  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(); }
  double cpu() const { return static_cast<double>(std::clock() - cpu0_) / CLOCKS_PER_SEC; }

 private:
  std::chrono::steady_clock::time_point wall0_;
  std::clock_t cpu0_;
};

// Interval index (into RunResult::intervals) of every particle id; empty without sieve intervals.
using IntervalOf = std::unordered_map<int, int>;

IntervalOf interval_of_particles(const Scene& scene, const std::vector<PlacedParticle>& particles) {
  IntervalOf out;
  const auto& e = scene.output.sieve_intervals_m;
  if (e.size() < 2) return out;
  const int n = static_cast<int>(e.size()) - 1;
  for (const PlacedParticle& p : particles) {
    // Monodisperse classes: the class diameter (an imported file's value agrees to 1e-6).
    const SizeClass& c = scene.particles.classes[static_cast<size_t>(p.size_class)];
    const double d = c.distribution ? p.diameter_m : c.diameter_m;
    const int j = static_cast<int>(std::upper_bound(e.begin(), e.end(), d) - e.begin()) - 1;  // e_j <= d < e_j+1
    out.emplace(p.id, p.size_class * n + std::clamp(j, 0, n - 1));
  }
  return out;
}

ResidualSample sample(const Engine& engine, const std::vector<ClassSummary>& classes, const IntervalOf& interval_of,
                      std::size_t n_intervals, double t_s) {
  ResidualSample s;
  s.t_s = t_s;
  engine.inventory(s.mass_kg, s.count);
  s.mass_kg.resize(classes.size());
  s.count.resize(classes.size());
  s.kinetic_energy_j = engine.kinetic_energy();
  if (n_intervals > 0) {
    s.interval_mass_kg.assign(n_intervals, 0.0);
    s.interval_count.assign(n_intervals, 0);
    const ParticleState& p = engine.state();
    for (int i = 0; i < engine.free_spheres(); ++i) {
      const int j = interval_of.at(p.id[i]);
      s.interval_mass_kg[static_cast<size_t>(j)] += p.mass[i];
      ++s.interval_count[static_cast<size_t>(j)];
    }
    const BodyState& b = engine.bodies();
    for (int k = 0; k < b.size(); ++k) {
      const int j = interval_of.at(b.id[k]);
      s.interval_mass_kg[static_cast<size_t>(j)] += b.mass[k];
      ++s.interval_count[static_cast<size_t>(j)];
    }
  }
  return s;
}

}  // namespace

Frame capture_frame(const Engine& engine, double t_s) {
  Frame f;
  f.t_s = t_s;
  const auto& p = engine.state();
  // Spheres in their original order (ParticleState::origin: free spheres may have been reordered).
  std::vector<int> order(static_cast<size_t>(p.size()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int c) { return p.origin[a] < p.origin[c]; });
  const BodyState& b = engine.bodies();
  for (const int i : order) {
    f.id.push_back(p.id[i]);
    f.size_class.push_back(p.size_class[i]);
    f.radius_m.push_back(p.radius[i]);
    f.x_m.push_back(p.x[i].x());
    f.y_m.push_back(p.x[i].y());
    f.z_m.push_back(p.x[i].z());
    // Clump members move with their body: v_i = V + w x (x_i - X) (particles.h).
    const int k = p.body[i];
    const Vec3 v = k < 0 ? p.v[i] : Vec3(b.v[k] + b.omega[k].cross(p.x[i] - b.x[k]));
    f.vx_m_s.push_back(v.x());
    f.vy_m_s.push_back(v.y());
    f.vz_m_s.push_back(v.z());
    const Vec3 w = k < 0 ? p.omega[i] : b.omega[k];
    f.wx_rad_s.push_back(w.x());
    f.wy_rad_s.push_back(w.y());
    f.wz_rad_s.push_back(w.z());
    const Eigen::Quaterniond q = k < 0 ? Eigen::Quaterniond::Identity() : b.q[k];
    f.qw.push_back(q.w());
    f.qx.push_back(q.x());
    f.qy.push_back(q.y());
    f.qz.push_back(q.z());
  }
  return f;
}

RunResult run(const Scene& scene, const RunHooks& hooks) {
  if (auto problems = validate(scene); !problems.empty()) throw SceneError(std::move(problems));
  if (scene.run.resolution)
    throw SceneError(std::vector<Problem>{{"/run/resolution", "an automatic resolution must be resolved before the run "
                                                              "(jobs::resolve_auto; the CLI and the workers do this)"}});
  const Stopwatch total;
  const std::vector<PlacedParticle> placed = initial_particles(scene);
  const IntervalOf interval_of = interval_of_particles(scene, placed);
  Engine engine(scene, placed);
  const double dt = engine.dt();
  // A saved bed: settle-phase states settle on for settle_time_s (0: none); vibrate-phase states
  // continue the vibration at their step, which needs the time step they were saved with.
  const auto* restored = std::get_if<StatePacking>(&scene.particles.packing);
  const bool resume_vibration = restored && restored->state.phase == SavedPhase::vibrate;
  if (resume_vibration && restored->state.dt_s != dt)
    throw SceneError(std::vector<Problem>{{"/particles/packing/path", "the state was saved during vibration with dt = " +
                                                      std::to_string(restored->state.dt_s) + " s; this scene has dt = " +
                                                      std::to_string(dt) + " s (only a settle-phase state can change it)"}});

  RunResult result;
  for (size_t k = 0; k < scene.particles.classes.size(); ++k) {
    ClassSummary cs;
    cs.name = scene.particles.classes[k].name;
    const SizeClass& sc = scene.particles.classes[k];
    const ShapeProperties sp = shape_properties(sc.shape, sc.diameter_m, scene.particles.density_kg_m3);
    cs.diameter_m = sc.diameter_m;
    cs.sieve_diameter_m = sp.sieve_diameter_m;
    cs.volume_equivalent_diameter_m = sp.volume_equivalent_diameter_m;
    cs.member_spheres = static_cast<int>(sp.radius_m.size());
    cs.particle_mass_kg = engine.material().class_mass_kg[k];
    result.classes.push_back(cs);
  }
  if (const auto& e = scene.output.sieve_intervals_m; e.size() >= 2)
    for (size_t k = 0; k < scene.particles.classes.size(); ++k)
      for (size_t j = 0; j + 1 < e.size(); ++j) result.intervals.push_back({static_cast<int>(k), e[j], e[j + 1], 0, 0.0});
  const std::size_t n_intervals = result.intervals.size();
  Diagnostics& diag = result.diagnostics;
  diag.dt_s = dt;
  diag.min_contact_time_s = engine.material().min_contact_time_s;
  diag.pass_plane_z_m = engine.pass_plane_z();
  diag.neighbor_skin_m = engine.skin();

  const std::int64_t n_settle = resume_vibration ? 0 : steps_for(scene.run.settle_time_s, dt);
  const std::int64_t s_resume = resume_vibration ? restored->state.step : 0;
  const std::int64_t n_vibrate = steps_for(scene.run.simulated_time_s, dt, 1);
  const std::int64_t n_out = steps_for(scene.run.output_interval_s, dt, 1);
  const std::int64_t n_total = n_settle + n_vibrate;
  const std::int64_t every = hooks.progress_every_steps > 0 ? hooks.progress_every_steps : 2000;
  std::int64_t step = 0;
  bool stopped = false;
  auto progress = [&](Phase phase, double t_end) {
    if (!hooks.on_progress || step % every != 0) return;
    Progress pr{phase, engine.time(), t_end, static_cast<double>(step) / static_cast<double>(n_total), step,
                engine.particle_count()};
    if (!hooks.on_progress(pr)) stopped = true;
  };

  auto saved_state = [&](SavedPhase phase, std::int64_t s) {
    engine.flush_removals();
    SavedState st = engine.save_state(phase, s);
    for (const ClassSummary& c : result.classes) {
      st.class_names.push_back(c.name);
      st.initial_count.push_back(c.initial_count);
      st.initial_mass_kg.push_back(c.initial_mass_kg);
    }
    if (phase == SavedPhase::vibrate) st.interval_loads = result.intervals;
    return st;
  };
  if (restored) {
    try {
      engine.restore_state(restored->state);
    } catch (const std::invalid_argument& e) {
      throw SceneError(std::vector<Problem>{{"/particles/packing/path", e.what()}});
    }
  }
  engine.set_time(resume_vibration ? restored->state.t_s : -static_cast<double>(n_settle) * dt);
  engine.set_blanking_plate(!resume_vibration);
  engine.set_deck_moving(resume_vibration, 0.0);
  if (!restored) engine.prepare();
  const Stopwatch settle;
  for (std::int64_t s = 0; s < n_settle && !stopped && !engine.instability(); ++s) {
    engine.step();
    ++step;
    progress(Phase::settle, 0.0);
  }
  diag.settle_wall_s = settle.wall();
  diag.settle_cpu_s = settle.cpu();
  diag.settle_steps = step;

  if (resume_vibration) {
    // The load is the one at t = 0 of the saved run.
    for (size_t k = 0; k < result.classes.size() && k < restored->state.initial_count.size(); ++k) {
      result.classes[k].initial_count = restored->state.initial_count[k];
      result.classes[k].initial_mass_kg = restored->state.initial_mass_kg[k];
    }
    // And that of each sieve interval: validate (above) has checked that the saved intervals are the
    // scene's, class by class and edge by edge (the load of an interval cannot be recovered from the
    // particles still on the screen).
    if (!result.intervals.empty()) result.intervals = restored->state.interval_loads;
  } else {
    if (hooks.on_state && !(hooks.save_state_at_s > 0.0) && !stopped && !engine.instability())
      hooks.on_state(saved_state(SavedPhase::settle, 0));
    // t = 0: blanking plate removed, vibration starts; the inventory on the screen is the load.
    engine.set_time(0.0);
    engine.set_blanking_plate(false);
    engine.set_deck_moving(true, 0.0);
    engine.reset_deck_onsets();
    std::vector<double> mass;
    std::vector<int> count;
    engine.flush_removals();
    engine.inventory(mass, count);
    for (size_t k = 0; k < result.classes.size(); ++k) {
      result.classes[k].initial_count = count[k];
      result.classes[k].initial_mass_kg = mass[k];
    }
  }
  const std::int64_t s_save = hooks.on_state && hooks.save_state_at_s > 0.0 ? steps_for(hooks.save_state_at_s, dt, 1) : -1;
  const bool vibrate = !stopped && !engine.instability();
  engine.flush_removals();  // the samples and frames read the compacted arrays
  if (vibrate && s_resume > 0) {
    if (s_resume % n_out == 0) result.samples.push_back(sample(engine, result.classes, interval_of, n_intervals, engine.time()));
  } else if (vibrate) {
    result.samples.push_back(sample(engine, result.classes, interval_of, n_intervals, 0.0));
    for (std::size_t j = 0; j < n_intervals; ++j) {
      result.intervals[j].initial_count = result.samples.back().interval_count[j];
      result.intervals[j].initial_mass_kg = result.samples.back().interval_mass_kg[j];
    }
    if (hooks.on_frame) hooks.on_frame(capture_frame(engine, 0.0));
  }
  double coordination_sum = 0.0;
  int coordination_samples = 0;
  const Stopwatch vib;
  for (std::int64_t s = s_resume + 1; vibrate && s <= n_vibrate; ++s) {
    diag.particle_steps += engine.particle_count();
    diag.sphere_steps += engine.sphere_count();
    diag.pair_steps += engine.pair_count();
    engine.step();
    ++step;
    const double t = static_cast<double>(s) * dt;
    engine.set_time(t);
    for (const auto& r : engine.removed_last_step())
      result.passages.push_back({r.particle_id, r.size_class, t, r.deck_contacts});
    if (engine.instability()) break;
    if (s % n_out == 0) {
      engine.flush_removals();
      result.samples.push_back(sample(engine, result.classes, interval_of, n_intervals, t));
      if (engine.sphere_count() > 0) {
        coordination_sum += 2.0 * static_cast<double>(engine.touching_pairs()) / engine.sphere_count();
        ++coordination_samples;
      }
      if (hooks.on_frame) hooks.on_frame(capture_frame(engine, t));
    }
    if (s == s_save) hooks.on_state(saved_state(SavedPhase::vibrate, s));
    progress(Phase::vibrate, scene.run.simulated_time_s);
    if (stopped) break;
  }
  diag.vibrate_wall_s = vib.wall();
  diag.vibrate_cpu_s = vib.cpu();
  diag.steps = step;
  diag.wall_time_s = total.wall();
  diag.cpu_time_s = total.cpu();
  diag.particle_steps_per_s = diag.vibrate_cpu_s > 0.0 ? static_cast<double>(diag.particle_steps) / diag.vibrate_cpu_s : 0.0;
  diag.sphere_steps_per_s = diag.vibrate_cpu_s > 0.0 ? static_cast<double>(diag.sphere_steps) / diag.vibrate_cpu_s : 0.0;
  diag.mean_coordination = coordination_samples > 0 ? coordination_sum / coordination_samples : 0.0;
  diag.max_overlap_ratio = engine.max_overlap_ratio();
  diag.neighbor_rebuilds = engine.neighbor_rebuilds();

  if (engine.instability()) {
    result.stop_reason = StopReason::unstable;
    result.instability = engine.instability();
  } else if (stopped) {
    result.stop_reason = StopReason::stopped_by_hook;
  }
  return result;
}

}  // namespace sievebench::solver
