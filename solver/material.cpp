#include "solver/material.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "solver/shape/shape_properties.h"
#include "solver/size_distribution.h"

namespace sievebench::solver {

double sphere_mass(double diameter_m, double density_kg_m3) {
  return density_kg_m3 * std::numbers::pi * diameter_m * diameter_m * diameter_m / 6.0;
}

double effective_mass(double m_i, double m_j) {
  if (std::isinf(m_j)) return m_i;
  return m_i * m_j / (m_i + m_j);
}

namespace {

// Pair of bodies (mass, contact radius) i with j; j's mass +infinity for a wall (then R* = r_i).
PairScale pair_scale(double m_i, double r_i, double m_j, double r_j, double density) {
  PairScale s;
  s.m_eff_kg = effective_mass(m_i, m_j);
  s.r_eff_m = std::isinf(m_j) ? r_i : r_i * r_j / (r_i + r_j);
  s.r_min_m = std::isinf(m_j) ? r_i : std::min(r_i, r_j);
  s.density_kg_m3 = density;
  return s;
}

// The pair kind's law derives the pair's coefficients and its contact time (exhaustive over laws).
PairParams make_pair(const ContactParams& c, const PairScale& lightest, const PairScale& pair) {
  PairParams p;
  p.law = std::visit([&](const auto& law) -> PairCoefficients { return derive_coefficients(law, c, lightest, pair); },
                     c.law);
  p.mu = c.friction;
  p.mu_r = c.rolling_friction;
  p.m_eff = pair.m_eff_kg;
  p.contact_time = std::visit([&](const auto& k) { return contact_time(k, pair); }, p.law);
  return p;
}

}  // namespace

MaterialTable derive_material(const Scene& scene) {
  MaterialTable t;
  const auto& classes = scene.particles.classes;
  const double rho = scene.particles.density_kg_m3;
  t.n_classes = static_cast<int>(classes.size());
  for (const auto& c : classes) {
    if (std::holds_alternative<SphereShape>(c.shape)) {
      t.class_mass_kg.push_back(sphere_mass(c.diameter_m, rho));
      t.member_mass_kg.push_back(t.class_mass_kg.back());
      t.contact_radius_m.push_back(0.5 * c.diameter_m);
    } else {
      const ShapeProperties sp = shape_properties(c.shape, c.diameter_m, rho);
      t.class_mass_kg.push_back(sp.mass_kg);
      t.member_mass_kg.push_back(sp.min_member_mass_kg);
      t.contact_radius_m.push_back(0.5 * sp.min_member_diameter_m);
    }
  }
  if (t.n_classes == 0) return t;
  // Smallest particle of each class: polydisperse classes scale the reference mass by
  // (min_m / diameter_m)^3 and the contact radius by min_m / diameter_m; member_mass_kg then holds
  // that particle's mass, so that the member loop below gives the time step the smallest particle's
  // contact (pair coefficients themselves stay those of the reference diameter_m).
  std::vector<double> lightest_mass = t.class_mass_kg, smallest_radius = t.contact_radius_m;
  for (int i = 0; i < t.n_classes; ++i) {
    const SizeClass& c = classes[static_cast<size_t>(i)];
    if (!c.distribution) continue;
    const double s = c.distribution->min_m / c.diameter_m;
    lightest_mass[static_cast<size_t>(i)] *= s * s * s;
    smallest_radius[static_cast<size_t>(i)] *= s;
    t.member_mass_kg[static_cast<size_t>(i)] *= s * s * s;
  }
  const int lightest =
      static_cast<int>(std::min_element(lightest_mass.begin(), lightest_mass.end()) - lightest_mass.begin());
  const double m_min = lightest_mass[lightest], r_light = smallest_radius[lightest];
  const double inf = std::numeric_limits<double>::infinity();
  const ContactParams& cpp = scene.material.particle_particle;
  const ContactParams& cpw = scene.material.particle_wall;
  const PairScale light_pp = pair_scale(m_min, r_light, m_min, r_light, rho);
  const PairScale light_pw = pair_scale(m_min, r_light, inf, 0.0, rho);
  t.min_contact_time_pp_s = inf;
  t.min_contact_time_pw_s = inf;
  t.particle_particle.resize(static_cast<size_t>(t.n_classes * t.n_classes));
  for (int i = 0; i < t.n_classes; ++i) {
    const double ri = t.contact_radius_m[i];
    for (int j = 0; j < t.n_classes; ++j) {
      const PairScale s = pair_scale(t.class_mass_kg[i], ri, t.class_mass_kg[j], t.contact_radius_m[j], rho);
      t.particle_particle[i * t.n_classes + j] = make_pair(cpp, light_pp, s);
      t.min_contact_time_pp_s = std::min(t.min_contact_time_pp_s, t.particle_particle[i * t.n_classes + j].contact_time);
    }
    t.particle_wall.push_back(make_pair(cpw, light_pw, pair_scale(t.class_mass_kg[i], ri, inf, 0.0, rho)));
    t.min_contact_time_pw_s = std::min(t.min_contact_time_pw_s, t.particle_wall.back().contact_time);
  }
  // Clumps: the time step must also resolve a contact of the lightest member spheres taken alone
  // (docs/screening-models.md §4.4): t_c of two / one such members with their own damping.
  for (int i = 0; i < t.n_classes; ++i) {
    if (t.member_mass_kg[i] == t.class_mass_kg[i]) continue;
    const double ri = smallest_radius[i];
    for (int j = 0; j < t.n_classes; ++j) {
      const PairScale s = pair_scale(t.member_mass_kg[i], ri, t.member_mass_kg[j], smallest_radius[j], rho);
      t.min_contact_time_pp_s = std::min(t.min_contact_time_pp_s, make_pair(cpp, light_pp, s).contact_time);
    }
    t.min_contact_time_pw_s = std::min(
        t.min_contact_time_pw_s, make_pair(cpw, light_pw, pair_scale(t.member_mass_kg[i], ri, inf, 0.0, rho)).contact_time);
  }
  t.min_contact_time_s = std::min(t.min_contact_time_pp_s, t.min_contact_time_pw_s);
  return t;
}

}  // namespace sievebench::solver
