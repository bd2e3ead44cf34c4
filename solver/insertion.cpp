#include "solver/insertion.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <sstream>

#include "solver/material.h"
#include "solver/shape/shape_properties.h"
#include "solver/simulation.h"
#include "solver/saved_state.h"
#include "solver/size_distribution.h"
#include "solver/types.h"

namespace sievebench::solver {

std::vector<int> class_counts(const Scene& scene) {
  const auto& classes = scene.particles.classes;
  std::vector<int> counts(classes.size(), 0);
  if (const auto* ip = std::get_if<ImportedPacking>(&scene.particles.packing)) {
    for (const auto& p : ip->particles)
      if (p.size_class >= 0 && p.size_class < static_cast<int>(counts.size())) ++counts[p.size_class];
    return counts;
  }
  if (const auto* sp = std::get_if<StatePacking>(&scene.particles.packing)) {
    for (const auto& p : saved_state_particles(sp->state))
      if (p.size_class >= 0 && p.size_class < static_cast<int>(counts.size())) ++counts[p.size_class];
    return counts;
  }
  for (size_t k = 0; k < classes.size(); ++k) {
    if (classes[k].count) {
      counts[k] = *classes[k].count;
    } else {
      const double m = mean_particle_mass(classes[k], scene.particles.density_kg_m3);
      counts[k] = static_cast<int>(std::llround(classes[k].mass_fraction.value_or(0.0) *
                                                scene.particles.total_mass_kg.value_or(0.0) / m));
    }
  }
  return counts;
}

namespace {

// Uniform grid of placed particles for the overlap test of random sequential addition.
class PlacementGrid {
 public:
  PlacementGrid(const Vec3& lo, const Vec3& hi, double cell) : lo_(lo), cell_(cell) {
    for (int d = 0; d < 3; ++d) dims_[d] = std::max(1, static_cast<int>(std::ceil((hi[d] - lo[d]) / cell)));
    heads_.assign(static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2], -1);
  }
  int coord(double v, int d) const {
    return std::clamp(static_cast<int>(std::floor((v - lo_[d]) / cell_)), 0, dims_[d] - 1);
  }
  // Spheres already placed (free spheres and clump members), for the overlap test.
  struct Ball {
    Vec3 c;
    double r;
  };
  bool free(const Vec3& c, double r, double gap) const {
    int c0[3], c1[3];
    for (int d = 0; d < 3; ++d) {
      c0[d] = coord(c[d] - cell_, d);
      c1[d] = coord(c[d] + cell_, d);
    }
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x)
          for (int k = heads_[index(x, y, z)]; k >= 0; k = next_[k]) {
            const Ball& q = balls_[k];
            const double lim = r + q.r + gap;
            const double dx = c.x() - q.c.x(), dy = c.y() - q.c.y(), dz = c.z() - q.c.z();
            if (dx * dx + dy * dy + dz * dz < lim * lim) return false;
          }
    return true;
  }
  void insert(const Vec3& c, double r) {
    const size_t cell = index(coord(c.x(), 0), coord(c.y(), 1), coord(c.z(), 2));
    next_.push_back(heads_[cell]);
    heads_[cell] = static_cast<int>(balls_.size());
    balls_.push_back({c, r});
  }

 private:
  size_t index(int x, int y, int z) const { return (static_cast<size_t>(z) * dims_[1] + y) * dims_[0] + x; }
  Vec3 lo_;
  double cell_;
  int dims_[3];
  std::vector<int> heads_;
  std::vector<int> next_;
  std::vector<Ball> balls_;
};

// Uniformly random rotation (Shoemake 1992): unit quaternion from three uniforms.
Eigen::Quaterniond random_orientation(std::mt19937_64& rng) {
  const double u1 = unit_uniform(rng()), u2 = unit_uniform(rng()), u3 = unit_uniform(rng());
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * M_PI * u2, t3 = 2.0 * M_PI * u3;
  return Eigen::Quaterniond(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3)).normalized();
}

}  // namespace

std::vector<PlacedParticle> initial_particles(const Scene& scene) {
  if (const auto* ip = std::get_if<ImportedPacking>(&scene.particles.packing)) return ip->particles;
  if (const auto* sp = std::get_if<StatePacking>(&scene.particles.packing)) return saved_state_particles(sp->state);
  const auto& rp = std::get<RandomPacking>(scene.particles.packing);
  const auto& classes = scene.particles.classes;
  const std::vector<int> counts = class_counts(scene);
  std::vector<int> order(classes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return classes[a].diameter_m > classes[b].diameter_m; });
  std::vector<ShapeProperties> props;
  for (const auto& c : classes) props.push_back(shape_properties(c.shape, c.diameter_m, scene.particles.density_kg_m3));
  // Cells fit the largest sphere or member: polydisperse classes scale to max_m.
  double cell = 0.0;
  for (size_t k = 0; k < classes.size(); ++k)
    for (const double r : props[k].radius_m) cell = std::max(cell, 2.0 * r * (max_diameter(classes[k]) / classes[k].diameter_m));
  const double gap = rp.min_gap_m;
  const double z_max = rp.z_max_m.value_or(scene.deck.side_wall_height_m);
  const double hl = 0.5 * scene.deck.length_m, hw = 0.5 * scene.deck.width_m;
  PlacementGrid grid(Vec3(-hl, -hw, rp.z_min_m), Vec3(hl, hw, z_max), cell + gap);
  std::mt19937_64 rng(scene.run.seed);
  std::vector<PlacedParticle> placed;
  int next_id = 1;
  std::vector<Vec3> members;
  for (const int k : order) {
    // Polydisperse: diameters from the class's own stream, placed largest first.
    std::vector<double> diameters;
    if (classes[k].distribution) {
      diameters = sample_diameters(*classes[k].distribution, counts[k], diameter_stream_seed(scene.run.seed, k));
      std::sort(diameters.begin(), diameters.end(), std::greater<>());
    }
    const ShapeProperties& sp = props[k];
    for (int n = 0; n < counts[k]; ++n) {
      const double d = diameters.empty() ? classes[k].diameter_m : diameters[static_cast<size_t>(n)], r = 0.5 * d;
      const double s = d / classes[k].diameter_m;  // clump scale (1 when monodisperse)
      bool ok = false;
      for (int attempt = 0; attempt < rp.max_attempts_per_particle && !ok; ++attempt) {
        if (sp.sphere) {
          const double ax = hl - r - gap, ay = hw - r - gap;
          const double z0 = rp.z_min_m + r, z1 = z_max - r;
          const Vec3 c(-ax + 2.0 * ax * unit_uniform(rng()), -ay + 2.0 * ay * unit_uniform(rng()),
                       z0 + (z1 - z0) * unit_uniform(rng()));
          if (!grid.free(c, r, gap)) continue;
          grid.insert(c, r);
          placed.push_back({next_id++, k, d, c.x(), c.y(), c.z()});
          ok = true;
          continue;
        }
        // Clump: orientation first, then the centre of mass uniform in the box shrunk by the
        // oriented body's extents, so the whole body lies inside.
        const Eigen::Quaterniond q = random_orientation(rng);
        const Eigen::Matrix3d rot = q.toRotationMatrix();
        Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
        members.clear();
        for (size_t m = 0; m < sp.offset_m.size(); ++m) {
          members.push_back(rot * (s * sp.offset_m[m]));
          lo = lo.cwiseMin(members.back() - Vec3::Constant(s * sp.radius_m[m]));
          hi = hi.cwiseMax(members.back() + Vec3::Constant(s * sp.radius_m[m]));
        }
        const Vec3 box_lo(-hl + gap - lo.x(), -hw + gap - lo.y(), rp.z_min_m - lo.z());
        const Vec3 box_hi(hl - gap - hi.x(), hw - gap - hi.y(), z_max - hi.z());
        if (!(box_lo.array() <= box_hi.array()).all()) continue;
        const Vec3 c(box_lo.x() + (box_hi.x() - box_lo.x()) * unit_uniform(rng()),
                     box_lo.y() + (box_hi.y() - box_lo.y()) * unit_uniform(rng()),
                     box_lo.z() + (box_hi.z() - box_lo.z()) * unit_uniform(rng()));
        bool clear = true;
        for (size_t m = 0; m < members.size() && clear; ++m) clear = grid.free(c + members[m], s * sp.radius_m[m], gap);
        if (!clear) continue;
        for (size_t m = 0; m < members.size(); ++m) grid.insert(c + members[m], s * sp.radius_m[m]);
        placed.push_back({next_id++, k, d, c.x(), c.y(), c.z(), q.w(), q.x(), q.y(), q.z()});
        ok = true;
      }
      if (!ok) {
        std::ostringstream os;
        os << "random packing failed: could not place particle " << n + 1 << " of " << counts[k] << " of class '"
           << classes[k].name << "' after " << rp.max_attempts_per_particle
           << " attempts (fill box too small for the inventory)";
        throw SceneError({{"/particles/packing", os.str()}});
      }
    }
  }
  return placed;
}

}  // namespace sievebench::solver
