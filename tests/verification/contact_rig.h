// Single-contact rigs for the verification tests: an Engine with one or two spheres, gravity off
// unless asked, over a blank deck (a punched plate whose cell block is empty, i.e. a solid plane)
// or the G1 plate.
#pragma once

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "solver/contact/hertz_law.h"
#include "solver/engine.h"
#include "solver/insertion.h"
#include "tests/solver/test_scenes.h"

namespace sievebench::solver::testing {

// Deck of 1 x 1 m with no hole cell (pitch > deck): the top face is a plane z = 0 everywhere.
inline Scene blank_deck_scene(double restitution, double friction, double gravity) {
  Scene s = base_scene();
  s.deck.length_m = 1.0;
  s.deck.width_m = 1.0;
  s.deck.surface = PunchedPlate{1.0e-6, 2.0, HoleShape::square, 0.0};
  s.material.particle_particle.restitution = restitution;
  s.material.particle_wall.restitution = restitution;
  s.material.particle_particle.friction = friction;
  s.material.particle_wall.friction = friction;
  s.gravity_m_s2 = gravity;
  return s;
}

inline void set_time_step(Scene& s, double fraction_of_tc) {
  s.run.time_step = ContactTimeFraction{fraction_of_tc};
  s.run.output_interval_s = 1.0;  // only sets the rounding of dt (output interval / whole steps)
}

// ---- normal laws for the typed verification suites ------------------------------------------
// The gtest type list is taken from NormalLawParams (solver/scene.h), so a new law is picked up by
// every suite and must state its rig (parameters, static overlap, reference impact) to compile.

// Reference impact of one law: restitution and contact time of a free head-on impact at speed v of a
// pair with reduced mass m and radius R (no gravity).
struct ReferenceImpact {
  double restitution = 0.0;
  double contact_time_s = 0.0;
};

// Damped Hertz impact (hertz_law.h) integrated independently of the engine: classical RK4 on
//   m x'' = -4/3 E* sqrt(R) x^(3/2) - c sqrt(2 E* sqrt(R x) m) x',  c = 2 sqrt(5/6) beta,
// x(0) = 0, x'(0) = v, with 20 000 steps per undamped contact time (RK4 error ~ (1/20000)^4; the
// x^(1/4) kink at the ends limits it to ~1e-6 relative), until x < 0 again; the crossing is
// interpolated linearly.
inline ReferenceImpact hertz_reference_impact(double e_star, double damping_factor, double m, double r, double v) {
  const double k = 4.0 / 3.0 * e_star * std::sqrt(r);
  auto accel = [&](double x, double u) {
    if (x <= 0.0) return 0.0;
    const double s_n = 2.0 * e_star * std::sqrt(r * x);
    return (-k * x * std::sqrt(x) - damping_factor * std::sqrt(s_n * m) * u) / m;
  };
  const double tc0 = hertz_contact_time(m, r, e_star, v);
  const double h = tc0 / 20000.0;
  double x = 0.0, u = v, t = 0.0;
  for (int i = 0; i < 400000; ++i) {
    const double k1x = u, k1u = accel(x, u);
    const double k2x = u + 0.5 * h * k1u, k2u = accel(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = accel(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = accel(x + h * k3x, u + h * k3u);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double un = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (i > 0 && xn <= 0.0) {
      const double f = x / (x - xn);
      return {-(u + f * (un - u)) / v, t + f * h};
    }
    x = xn;
    u = un;
    t += h;
  }
  return {0.0, 0.0};
}

template <class Law>
struct LawRig;

template <>
struct LawRig<LinearSpringParams> {
  static constexpr const char* name = "Linear";
  static void apply(Scene&) {}  // base_scene: k_n = 1e4 N/m, k_t/k_n = 2/7
  // Overlap of a sphere resting on the plane under weight w [m].
  static double static_overlap(const Scene& s, double weight_n, double) {
    return weight_n / *std::get<LinearSpringParams>(s.material.particle_wall.law).normal_stiffness_n_per_m;
  }
  // The linear law's restitution is e and its contact time exact (linear_law.h).
  static ReferenceImpact reference(const PairParams& p, double e, double, double) { return {e, p.contact_time}; }
};

template <>
struct LawRig<HertzMindlinParams> {
  static constexpr const char* name = "Hertz";
  // A soft DEM modulus (E = 1e7 Pa, nu = 0.3): t_c(1 m/s) ~ 3e-4 s for 3 mm spheres.
  static void apply(Scene& s) {
    const HertzMindlinParams h{1.0e7, 0.3};
    s.material.particle_particle.law = h;
    s.material.particle_wall.law = h;
  }
  static double static_overlap(const Scene& s, double weight_n, double r) {
    const auto& h = std::get<HertzMindlinParams>(s.material.particle_wall.law);
    const double e_star = hertz_effective_modulus(h.youngs_modulus_pa, h.poisson_ratio);
    return std::pow(weight_n / (4.0 / 3.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
  }
  static ReferenceImpact reference(const PairParams& p, double, double r_eff, double v) {
    const auto& k = std::get<HertzCoefficients>(p.law);
    return hertz_reference_impact(k.e_star_pa, k.damping_factor, p.m_eff, r_eff, v);
  }
};

template <class V>
struct LawTypesOf;
template <class... L>
struct LawTypesOf<std::variant<L...>> {
  using type = ::testing::Types<L...>;
};
using Laws = LawTypesOf<NormalLawParams>::type;

struct LawName {
  template <class L>
  static std::string GetName(int) {
    return LawRig<L>::name;
  }
};

}  // namespace sievebench::solver::testing
