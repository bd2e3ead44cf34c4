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

double damping_ratio(double restitution) {
  const double l = std::log(restitution);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double normal_damping(double stiffness_n_per_m, double m_eff_kg, double restitution) {
  return 2.0 * damping_ratio(restitution) * std::sqrt(stiffness_n_per_m * m_eff_kg);
}

double contact_time(double stiffness_n_per_m, double damping_n_s_per_m, double m_eff_kg) {
  const double beta = damping_n_s_per_m / (2.0 * m_eff_kg);
  const double w2 = stiffness_n_per_m / m_eff_kg - beta * beta;
  if (!(w2 > 0.0)) return std::numeric_limits<double>::infinity();
  return std::numbers::pi / std::sqrt(w2);
}

double stiffness_for_contact_time(double contact_time_s, double m_eff_kg, double restitution) {
  const double l = std::log(restitution) / contact_time_s;
  const double w = std::numbers::pi / contact_time_s;
  return m_eff_kg * (w * w + l * l);
}

double derive_stiffness(const ContactParams& params, double m_eff_lightest_kg) {
  if (params.normal_stiffness_n_per_m) return *params.normal_stiffness_n_per_m;
  return stiffness_for_contact_time(*params.collision_time_s, m_eff_lightest_kg, params.restitution);
}

namespace {

PairParams make_pair(const ContactParams& c, double k_n, double m_eff) {
  PairParams p;
  p.k_n = k_n;
  p.m_eff = m_eff;
  p.gamma_n = normal_damping(k_n, m_eff, c.restitution);
  p.k_t = c.tangential_stiffness_ratio * k_n;
  p.mu = c.friction;
  p.mu_r = c.rolling_friction;
  p.contact_time = contact_time(k_n, p.gamma_n, m_eff);
  return p;
}

}  // namespace

MaterialTable derive_material(const Scene& scene) {
  MaterialTable t;
  const auto& classes = scene.particles.classes;
  t.n_classes = static_cast<int>(classes.size());
  for (const auto& c : classes) {
    if (std::holds_alternative<SphereShape>(c.shape)) {
      t.class_mass_kg.push_back(sphere_mass(c.diameter_m, scene.particles.density_kg_m3));
      t.member_mass_kg.push_back(t.class_mass_kg.back());
    } else {
      const ShapeProperties sp = shape_properties(c.shape, c.diameter_m, scene.particles.density_kg_m3);
      t.class_mass_kg.push_back(sp.mass_kg);
      t.member_mass_kg.push_back(sp.min_member_mass_kg);
    }
  }
  if (t.n_classes == 0) return t;
  // Lightest particle of each class: polydisperse classes scale their reference mass by
  // (min_m / diameter_m)^3, and so does the smallest member (the time step follows it).
  std::vector<double> lightest = t.class_mass_kg;
  for (int i = 0; i < t.n_classes; ++i) {
    const SizeClass& c = classes[static_cast<size_t>(i)];
    if (!c.distribution) continue;
    const double s3 = std::pow(c.distribution->min_m / c.diameter_m, 3);
    lightest[static_cast<size_t>(i)] *= s3;
    t.member_mass_kg[static_cast<size_t>(i)] *= s3;
  }
  const double m_min = *std::min_element(lightest.begin(), lightest.end());
  const double inf = std::numeric_limits<double>::infinity();
  const double k_pp = derive_stiffness(scene.material.particle_particle, effective_mass(m_min, m_min));
  const double k_pw = derive_stiffness(scene.material.particle_wall, m_min);
  t.min_contact_time_s = inf;
  t.particle_particle.resize(static_cast<size_t>(t.n_classes * t.n_classes));
  for (int i = 0; i < t.n_classes; ++i) {
    for (int j = 0; j < t.n_classes; ++j) {
      const double m = effective_mass(t.class_mass_kg[i], t.class_mass_kg[j]);
      t.particle_particle[i * t.n_classes + j] = make_pair(scene.material.particle_particle, k_pp, m);
      t.min_contact_time_s = std::min(t.min_contact_time_s, t.particle_particle[i * t.n_classes + j].contact_time);
    }
    t.particle_wall.push_back(make_pair(scene.material.particle_wall, k_pw, effective_mass(t.class_mass_kg[i], inf)));
    t.min_contact_time_s = std::min(t.min_contact_time_s, t.particle_wall.back().contact_time);
  }
  // Clumps: the time step must also resolve a contact of the lightest member spheres taken alone
  // (docs/screening-models.md §4.4): t_c of two / one such members with their own damping.
  for (int i = 0; i < t.n_classes; ++i) {
    if (t.member_mass_kg[i] == t.class_mass_kg[i]) continue;
    for (int j = 0; j < t.n_classes; ++j) {
      const double m = effective_mass(t.member_mass_kg[i], t.member_mass_kg[j]);
      t.min_contact_time_s = std::min(t.min_contact_time_s, make_pair(scene.material.particle_particle, k_pp, m).contact_time);
    }
    t.min_contact_time_s =
        std::min(t.min_contact_time_s, make_pair(scene.material.particle_wall, k_pw, t.member_mass_kg[i]).contact_time);
  }
  return t;
}

}  // namespace sievebench::solver
