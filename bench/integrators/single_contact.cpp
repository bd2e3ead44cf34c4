#include "bench/integrators/single_contact.h"

#include <cmath>
#include <limits>

#include "solver/engine.h"
#include "solver/material.h"

namespace sievebench::bench {

namespace {

using solver::Vec3;

constexpr double kR = 1.5e-3;     // 3 mm spheres
constexpr double kGap = 0.05e-3;  // base surface gap

// Flat 1 x 1 m deck (hole pitch larger than the deck: a plane z = 0), one class of 3 mm spheres.
solver::Scene rig_scene(solver::IntegratorKind scheme, double restitution, double gravity) {
  solver::Scene s;
  solver::SizeClass c;
  c.name = "fines";
  c.diameter_m = 2.0 * kR;
  c.count = 1;
  s.particles.classes = {c};
  solver::ContactParams p;
  p.restitution = restitution;
  p.friction = 0.5;
  p.law = solver::LinearSpringParams{1.0e4, std::nullopt, 2.0 / 7.0};
  s.material.particle_particle = p;
  s.material.particle_wall = p;
  s.deck.length_m = 1.0;
  s.deck.width_m = 1.0;
  s.deck.surface = solver::PunchedPlate{1.0e-6, 2.0, solver::HoleShape::square, 0.0};
  s.motion = solver::LinearMotion{25.0, 0.0, 0.7853981633974483};
  s.gravity_m_s2 = gravity;
  s.run.settle_time_s = 0.0;
  s.run.output_interval_s = 1.0;
  s.run.allow_unsafe_time_step = true;
  s.run.integrator = scheme;
  return s;
}

void place(solver::Scene& s, const std::vector<solver::PlacedParticle>& particles) {
  solver::ImportedPacking packing;
  packing.particles = particles;
  packing.source = "integrator_bench";
  s.particles.classes[0].count = static_cast<int>(particles.size());
  s.particles.packing = packing;
}

}  // namespace

ImpactResult impact(solver::IntegratorKind scheme, ContactRig rig, double restitution, double dt_over_tc,
                    double phase) {
  solver::Scene s = rig_scene(scheme, restitution, 0.0);
  const solver::MaterialTable mat = solver::derive_material(s);
  const solver::PairParams& pair = rig == ContactRig::pair ? mat.pp(0, 0) : mat.pw(0);
  const double dt = dt_over_tc * pair.contact_time;
  s.run.time_step = solver::FixedTimeStep{dt};
  const double gap = kGap + phase * 1.0 * dt;  // relative approach speed 1 m/s
  if (rig == ContactRig::pair)
    place(s, {{1, 0, 2 * kR, -kR - 0.5 * gap, 0.0, 0.02}, {2, 0, 2 * kR, kR + 0.5 * gap, 0.0, 0.02}});
  else
    place(s, {{1, 0, 2 * kR, 0.0, 0.0, kR + gap}});
  solver::Engine eng(s, [&] { return std::get<solver::ImportedPacking>(s.particles.packing).particles; }());
  auto& p = eng.state();
  if (rig == ContactRig::pair) {
    p.v[0] = Vec3(0.5, 0, 0);
    p.v[1] = Vec3(-0.5, 0, 0);
  } else {
    p.v[0] = Vec3(0, 0, -1.0);
  }
  auto overlap = [&] { return rig == ContactRig::pair ? 2 * kR - (p.x[1] - p.x[0]).norm() : kR - p.x[0].z(); };
  auto v_n = [&] { return rig == ContactRig::pair ? (p.v[1] - p.v[0]).x() : p.v[0].z(); };
  eng.prepare();
  const double v_before = v_n();
  ImpactResult out;
  out.dt_s = dt;
  out.expected_restitution = restitution;
  out.expected_contact_time_s = pair.contact_time;
  double prev = overlap(), t_on = std::numeric_limits<double>::quiet_NaN();
  const int budget = static_cast<int>(20.0 / dt_over_tc) + 200;
  for (int k = 1; k <= budget; ++k) {
    eng.step();
    if (eng.instability()) {
      out.unstable = true;
      return out;
    }
    const double o = overlap();
    if (o > 0.0 && prev <= 0.0 && std::isnan(t_on)) t_on = (k - 1 + prev / (prev - o)) * dt;
    if (o <= 0.0 && prev > 0.0) {
      const double t_off = (k - 1 + prev / (prev - o)) * dt;
      out.separated = true;
      out.contact_time_s = t_off - t_on;
      out.restitution = v_n() / v_before * -1.0;
      return out;
    }
    prev = o;
  }
  return out;
}

ImpactResult impact_phase_averaged(solver::IntegratorKind scheme, ContactRig rig, double restitution,
                                   double dt_over_tc, int phases) {
  ImpactResult mean;
  for (int j = 0; j < phases; ++j) {
    const ImpactResult r = impact(scheme, rig, restitution, dt_over_tc, (j + 0.5) / phases);
    mean.dt_s = r.dt_s;
    mean.expected_restitution = r.expected_restitution;
    mean.expected_contact_time_s = r.expected_contact_time_s;
    if (r.unstable || !r.separated) {
      mean.unstable = mean.unstable || r.unstable;
      return mean;
    }
    mean.restitution += r.restitution / phases;
    mean.contact_time_s += r.contact_time_s / phases;
  }
  mean.separated = true;
  return mean;
}

double elastic_energy_drift(solver::IntegratorKind scheme, double dt_over_tc, int bounces) {
  const double g = 9.81, h0 = 2.0e-3;
  solver::Scene s = rig_scene(scheme, 1.0, g);
  const solver::MaterialTable mat = solver::derive_material(s);
  s.run.time_step = solver::FixedTimeStep{dt_over_tc * mat.pw(0).contact_time};
  place(s, {{1, 0, 2 * kR, 0.0, 0.0, kR + h0}});
  solver::Engine eng(s, std::get<solver::ImportedPacking>(s.particles.packing).particles);
  eng.prepare();
  auto& p = eng.state();
  const double m = p.mass[0];
  auto energy = [&] { return 0.5 * m * p.v[0].squaredNorm() + m * g * p.x[0].z(); };
  const double e0 = energy();
  int seen = 0;
  bool was_up = false;
  // Each bounce: free flight 2 sqrt(2 h0 / g) plus one contact; twice that as the step budget.
  const double dt = eng.dt(), period = 2.0 * std::sqrt(2.0 * (h0 + kR) / g) + mat.pw(0).contact_time;
  const long budget = static_cast<long>(2.0 * bounces * period / dt) + 1000;
  for (long k = 0; k < budget && seen < bounces; ++k) {
    eng.step();
    if (eng.instability()) return std::numeric_limits<double>::quiet_NaN();
    const bool up = p.v[0].z() > 0.0;
    if (was_up && !up) ++seen;  // apex: free flight, no contact energy stored
    was_up = up;
  }
  if (seen < bounces) return std::numeric_limits<double>::quiet_NaN();
  return energy() / e0 - 1.0;
}

}  // namespace sievebench::bench
