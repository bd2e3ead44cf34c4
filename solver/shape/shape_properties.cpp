#include "solver/shape/shape_properties.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>

#include "solver/material.h"
#include "solver/shape/mass_properties.h"
#include "solver/shape/shape_library.h"
#include "solver/shape/sieve_size.h"

namespace sievebench::solver {

namespace {

// Raw template: members in the principal frame, per-unit-density mass properties, sieve diameter.
struct RawTemplate {
  MemberList members;
  double volume = 0.0;
  Vec3 moments = Vec3::Zero();
  double sieve = 0.0;
  double relative_error = 0.0;
  RotorSymmetry rotor = RotorSymmetry::asymmetric;
};

std::vector<double> signature(const ShapeSpec& shape) {
  std::vector<double> key{static_cast<double>(shape.index())};
  for (const auto& m : raw_members(shape)) {
    key.push_back(m.centre.x());
    key.push_back(m.centre.y());
    key.push_back(m.centre.z());
    key.push_back(m.radius);
  }
  return key;
}

std::shared_ptr<const RawTemplate> build(const ShapeSpec& shape) {
  auto t = std::make_shared<RawTemplate>();
  const MemberList raw = raw_members(shape);
  const MassProperties mp = union_mass_properties(raw);
  t->volume = mp.volume;
  t->moments = mp.principal_moments;
  t->relative_error = mp.relative_error;
  t->rotor = classify_rotor(t->moments, mp.relative_error);
  for (const auto& m : raw) t->members.push_back({mp.principal_axes.transpose() * (m.centre - mp.centroid), m.radius});
  t->sieve = sieve_size(t->members).diameter;
  return t;
}

std::shared_ptr<const RawTemplate> cached(const ShapeSpec& shape) {
  static std::mutex mutex;
  static std::map<std::vector<double>, std::shared_ptr<const RawTemplate>> cache;
  const auto key = signature(shape);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
  }
  auto t = build(shape);
  const std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, std::move(t)).first->second;
}

}  // namespace

ShapeProperties shape_properties(const ShapeSpec& shape, double diameter_m, double density_kg_m3) {
  ShapeProperties p;
  if (is_sphere(shape)) {
    const double r = 0.5 * diameter_m;
    p.sphere = true;
    p.offset_m = {Vec3::Zero()};
    p.radius_m = {r};
    p.volume_m3 = std::numbers::pi * diameter_m * diameter_m * diameter_m / 6.0;
    p.mass_kg = sphere_mass(diameter_m, density_kg_m3);
    p.principal_inertia_kg_m2 = Vec3::Constant(0.4 * p.mass_kg * r * r);
    p.sieve_diameter_m = diameter_m;
    p.volume_equivalent_diameter_m = diameter_m;
    p.bounding_radius_m = r;
    p.min_member_mass_kg = p.mass_kg;
    p.min_member_diameter_m = diameter_m;
    return p;
  }
  const auto t = cached(shape);
  const double s = diameter_m / t->sieve;
  p.sphere = false;
  double r_min = 1e300;
  for (const auto& m : t->members) {
    p.offset_m.push_back(s * m.centre);
    p.radius_m.push_back(s * m.radius);
    p.bounding_radius_m = std::max(p.bounding_radius_m, s * (m.centre.norm() + m.radius));
    r_min = std::min(r_min, s * m.radius);
  }
  p.volume_m3 = t->volume * s * s * s;
  p.mass_kg = density_kg_m3 * p.volume_m3;
  p.principal_inertia_kg_m2 = density_kg_m3 * std::pow(s, 5) * t->moments;
  p.sieve_diameter_m = diameter_m;
  p.volume_equivalent_diameter_m = std::cbrt(6.0 * p.volume_m3 / std::numbers::pi);
  p.min_member_diameter_m = 2.0 * r_min;
  p.min_member_mass_kg = sphere_mass(2.0 * r_min, density_kg_m3);
  p.mass_relative_error = t->relative_error;
  p.rotor = t->rotor;
  return p;
}

double particle_mass(const SizeClass& c, double density_kg_m3) {
  if (is_sphere(c.shape)) return sphere_mass(c.diameter_m, density_kg_m3);
  return shape_properties(c.shape, c.diameter_m, density_kg_m3).mass_kg;
}

}  // namespace sievebench::solver
