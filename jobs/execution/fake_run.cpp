#include "jobs/execution/fake_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>

namespace sievebench::jobs {
namespace {

double directive_number(const std::string& name, std::string_view key) {
  const std::size_t at = name.find(key);
  if (at == std::string::npos) return 0.0;
  return std::strtod(name.c_str() + at + key.size(), nullptr);
}

bool has_directive(const std::string& name, std::string_view key) { return name.find(key) != std::string::npos; }

double aperture_of(const solver::DeckSurface& s) {
  return std::visit([](const auto& surface) { return surface.aperture_m; }, s);
}

}  // namespace

solver::RunResult fake_run(const solver::Scene& scene, const solver::RunHooks& hooks) {
  const std::string& name = scene.name;
  if (has_directive(name, "fake:throw")) throw std::runtime_error("fake solver error");
  if (has_directive(name, "fake:bad_alloc")) throw std::bad_alloc();
  if (has_directive(name, "fake:abort")) std::abort();
  const double sleep_s = directive_number(name, "fake:sleep=");
  const bool unstable = has_directive(name, "fake:unstable");
  const double work_iterations = 1e6 * directive_number(name, "fake:work=");

  const auto wall_start = std::chrono::steady_clock::now();
  const auto& p = scene.particles;
  const double pi = std::acos(-1.0);
  solver::RunResult r;
  std::vector<int> count0(p.classes.size(), 0);
  if (const auto* imported = std::get_if<solver::ImportedPacking>(&p.packing)) {
    for (const auto& placed : imported->particles) {
      if (placed.size_class >= 0 && static_cast<std::size_t>(placed.size_class) < count0.size()) {
        ++count0[static_cast<std::size_t>(placed.size_class)];
      }
    }
  }
  for (std::size_t k = 0; k < p.classes.size(); ++k) {
    const auto& c = p.classes[k];
    const double m = p.density_kg_m3 * pi * c.diameter_m * c.diameter_m * c.diameter_m / 6.0;
    if (c.count) count0[k] = *c.count;
    if (c.mass_fraction && p.total_mass_kg) count0[k] = static_cast<int>(std::lround(*c.mass_fraction * *p.total_mass_kg / m));
    solver::ClassSummary cs;
    cs.name = c.name;
    cs.diameter_m = cs.sieve_diameter_m = cs.volume_equivalent_diameter_m = c.diameter_m;
    cs.particle_mass_kg = m;
    cs.initial_count = count0[k];
    cs.initial_mass_kg = m * count0[k];
    r.classes.push_back(cs);
  }
  const double a = aperture_of(scene.deck.surface);
  const double dt_out = scene.run.output_interval_s > 0 ? scene.run.output_interval_s : scene.run.simulated_time_s;
  const auto n_samples = static_cast<std::int64_t>(std::floor(scene.run.simulated_time_s / dt_out + 1e-9)) + 1;
  const double t_stop = unstable ? 0.5 * scene.run.simulated_time_s : scene.run.simulated_time_s;
  const double sleep_per_sample_s = sleep_s / static_cast<double>(n_samples);
  const auto work_per_sample = static_cast<std::int64_t>(work_iterations / static_cast<double>(n_samples));
  volatile double sink = 0.0;

  solver::Progress progress;
  progress.phase = solver::Phase::vibrate;
  progress.t_end_s = scene.run.simulated_time_s;
  std::vector<int> passed(p.classes.size(), 0);
  for (std::int64_t i = 0; i < n_samples; ++i) {
    const double t = static_cast<double>(i) * dt_out;
    if (t > t_stop + 1e-12) {
      r.stop_reason = solver::StopReason::unstable;
      r.instability = solver::Instability{t, 0, "fake instability (test double)"};
      break;
    }
    solver::ResidualSample s;
    s.t_s = t;
    for (std::size_t k = 0; k < p.classes.size(); ++k) {
      const double d = p.classes[k].diameter_m;
      const double rate = d < a ? 5.0 * (1.0 - d / a) : 0.0;
      const int remaining = static_cast<int>(std::lround(count0[k] * std::exp(-rate * t)));
      for (; passed[k] < count0[k] - remaining; ++passed[k]) {
        r.passages.push_back({static_cast<int>(r.passages.size()), static_cast<int>(k), t});
      }
      s.count.push_back(remaining);
      s.mass_kg.push_back(remaining * r.classes[k].particle_mass_kg);
    }
    r.samples.push_back(std::move(s));
    progress.t_s = t;
    progress.step = i;
    progress.fraction = static_cast<double>(i + 1) / static_cast<double>(n_samples);
    double x = 1.0 + 1e-9 * static_cast<double>(i);
    for (std::int64_t w = 0; w < work_per_sample; ++w) x = x * 0.999999 + 1e-6;  // dependent chain
    sink = sink + x;
    const auto slice_end = std::chrono::steady_clock::now() +
                           std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(sleep_per_sample_s));
    bool go_on = true;
    do {
      if (hooks.on_progress && !hooks.on_progress(progress)) go_on = false;
      const auto now = std::chrono::steady_clock::now();
      if (!go_on || now >= slice_end) break;
      const std::chrono::steady_clock::duration slice = std::chrono::milliseconds(5);
      std::this_thread::sleep_for(std::min(slice, slice_end - now));
    } while (true);
    if (!go_on) {
      r.stop_reason = solver::StopReason::stopped_by_hook;
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  r.diagnostics.steps = static_cast<std::int64_t>(r.samples.size());
  r.diagnostics.dt_s = dt_out;
  r.diagnostics.wall_time_s = r.diagnostics.vibrate_wall_s = wall;
  return r;
}

}  // namespace sievebench::jobs
