// The velocity-Verlet rigid-body kernel alone (solver/integrate/velocity_verlet.h), on G2's clump
// population (564 dumbbells, 351 tetrahedra with their real shape properties, random orientations,
// angular velocities and forces), in two variants measured alternately in one run:
//   exact   the bodies' own rotor symmetry (prolate dumbbells, spherical tetrahedra: exact top flow)
//   split   every body forced through the asymmetric splitting (the kernel before the exact flow)
// Prints ns per body-step for the first and second half-steps, median over the repeats.
// Usage: body_kernel_bench [steps=20000] [repeats=5]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "jobs/documents/gauge_scene.h"
#include "solver/integrate/velocity_verlet.h"
#include "solver/shape/shape_properties.h"

namespace {

using namespace sievebench::solver;

struct Population {
  BodyState b;
  ParticleState p;
};

Population g2_population(bool force_split) {
  const Scene s = sievebench::jobs::gauge_scene("g2");
  const double rho = s.particles.density_kg_m3;
  Population out;
  std::vector<ShapeProperties> props;
  for (const auto& c : s.particles.classes) props.push_back(shape_properties(c.shape, c.diameter_m, rho));
  out.b.offsets.resize(props.size());
  for (size_t k = 0; k < props.size(); ++k) out.b.offsets[k] = props[k].offset_m;
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  const int counts[2] = {564, 351};
  int id = 0;
  for (int cls = 0; cls < 2; ++cls)
    for (int n = 0; n < counts[cls]; ++n, ++id) {
      const ShapeProperties& sp = props[cls];
      const Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
      const Vec3 x = 0.01 * Vec3(g(rng), g(rng), g(rng));
      out.b.add(id, cls, cls, out.p.size(), sp.mass_kg, sp.principal_inertia_kg_m2, sp.bounding_radius_m, x, q,
                force_split ? RotorSymmetry::asymmetric : sp.rotor);
      for (size_t m = 0; m < sp.offset_m.size(); ++m) out.p.add_member(id, cls, id, sp.radius_m[m], sp.mass_kg, x);
    }
  for (int k = 0; k < out.b.size(); ++k) {
    out.b.set_omega(k, 20.0 * Vec3(g(rng), g(rng), g(rng)));
    out.b.force[k] = 1e-3 * Vec3(g(rng), g(rng), g(rng));
    out.b.torque[k] = 1e-7 * Vec3(g(rng), g(rng), g(rng));
  }
  return out;
}

struct Timing {
  double first_ns = 0.0, second_ns = 0.0;
};

Timing measure(Population& pop, int steps, double dt) {
  using clock = std::chrono::steady_clock;
  const VelocityVerlet vv;
  double first = 0.0, second = 0.0, sink = 0.0;
  int too_fast = 0;
  for (int s = 0; s < steps; ++s) {
    const auto t0 = clock::now();
    sink += first_half(vv, pop.b, pop.p, dt);
    const auto t1 = clock::now();
    too_fast += second_half(vv, pop.b, pop.p, dt, 1e10) >= 0;
    const auto t2 = clock::now();
    first += std::chrono::duration<double>(t1 - t0).count();
    second += std::chrono::duration<double>(t2 - t1).count();
  }
  if (sink < 0.0 || too_fast > 0) std::printf("unexpected: %g %d\n", sink, too_fast);  // keeps the work observable
  const double per = 1e9 / (static_cast<double>(steps) * pop.b.size());
  return {first * per, second * per};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 20000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  const double dt = 5.568e-6;  // G2's step
  Population exact = g2_population(false), split = g2_population(true);
  std::vector<double> e1, e2, s1, s2;
  for (int r = 0; r < repeats; ++r) {
    const Timing te = measure(exact, steps, dt);
    const Timing ts = measure(split, steps, dt);
    e1.push_back(te.first_ns), e2.push_back(te.second_ns), s1.push_back(ts.first_ns), s2.push_back(ts.second_ns);
  }
  std::printf("bodies %d  steps %d  repeats %d (medians, ns per body-step)\n", exact.b.size(), steps, repeats);
  std::printf("exact  first_half %.1f  second_half %.1f  total %.1f\n", median(e1), median(e2), median(e1) + median(e2));
  std::printf("split  first_half %.1f  second_half %.1f  total %.1f\n", median(s1), median(s2), median(s1) + median(s2));
  std::printf("split / exact %.2f\n", (median(s1) + median(s2)) / (median(e1) + median(e2)));
  return 0;
}
