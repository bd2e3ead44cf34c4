#include "solver/simulation.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <ctime>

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

ResidualSample sample(const Engine& engine, const std::vector<ClassSummary>& classes, double t_s) {
  ResidualSample s;
  s.t_s = t_s;
  engine.inventory(s.mass_kg, s.count);
  s.mass_kg.resize(classes.size());
  s.count.resize(classes.size());
  s.kinetic_energy_j = engine.kinetic_energy();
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
  }
  return f;
}

RunResult run(const Scene& scene, const RunHooks& hooks) {
  if (auto problems = validate(scene); !problems.empty()) throw SceneError(std::move(problems));
  if (scene.run.resolution)
    throw SceneError(std::vector<Problem>{{"/run/resolution", "an automatic resolution must be resolved before the run "
                                                              "(jobs::resolve_auto; the CLI and the workers do this)"}});
  const Stopwatch total;
  Engine engine(scene, initial_particles(scene));
  const double dt = engine.dt();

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
  Diagnostics& diag = result.diagnostics;
  diag.dt_s = dt;
  diag.min_contact_time_s = engine.material().min_contact_time_s;
  diag.pass_plane_z_m = engine.pass_plane_z();
  diag.neighbor_skin_m = engine.skin();

  const std::int64_t n_settle = steps_for(scene.run.settle_time_s, dt);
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

  engine.set_time(-static_cast<double>(n_settle) * dt);
  engine.set_blanking_plate(true);
  engine.set_deck_moving(false);
  engine.prepare();
  const Stopwatch settle;
  for (std::int64_t s = 0; s < n_settle && !stopped && !engine.instability(); ++s) {
    engine.step();
    ++step;
    progress(Phase::settle, 0.0);
  }
  diag.settle_wall_s = settle.wall();
  diag.settle_cpu_s = settle.cpu();
  diag.settle_steps = step;

  // t = 0: blanking plate removed, vibration starts; the inventory on the screen is the load.
  engine.set_time(0.0);
  engine.set_blanking_plate(false);
  engine.set_deck_moving(true, 0.0);
  engine.reset_deck_onsets();
  {
    std::vector<double> mass;
    std::vector<int> count;
    engine.inventory(mass, count);
    for (size_t k = 0; k < result.classes.size(); ++k) {
      result.classes[k].initial_count = count[k];
      result.classes[k].initial_mass_kg = mass[k];
    }
  }
  const bool vibrate = !stopped && !engine.instability();
  if (vibrate) {
    result.samples.push_back(sample(engine, result.classes, 0.0));
    if (hooks.on_frame) hooks.on_frame(capture_frame(engine, 0.0));
  }
  const Stopwatch vib;
  for (std::int64_t s = 1; vibrate && s <= n_vibrate; ++s) {
    diag.particle_steps += engine.particle_count();
    diag.sphere_steps += engine.sphere_count();
    engine.step();
    ++step;
    const double t = static_cast<double>(s) * dt;
    engine.set_time(t);
    for (const auto& r : engine.removed_last_step())
      result.passages.push_back({r.particle_id, r.size_class, t, r.deck_contacts});
    if (engine.instability()) break;
    if (s % n_out == 0) {
      result.samples.push_back(sample(engine, result.classes, t));
      if (hooks.on_frame) hooks.on_frame(capture_frame(engine, t));
    }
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
