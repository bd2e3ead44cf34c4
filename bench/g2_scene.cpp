#include "bench/g2_scene.h"

#include "bench/g1_scene.h"

namespace sievebench::bench {

solver::Scene g2_scene() {
  using namespace solver;
  Scene s = g1_scene();
  s.name = "G2";
  auto& c = s.particles.classes;
  c[0].shape = DumbbellShape{0.5};
  c[1].shape = TetrahedronShape{1.0};
  for (auto& k : c) {
    k.count.reset();
    k.mass_fraction = 1.0 / 3.0;
  }
  s.particles.total_mass_kg = 0.10099;
  s.particles.packing = RandomPacking{0.5e-3, 0.04, 0.05e-3, 100000};
  s.run.time_step = ContactTimeFraction{0.05};
  s.run.seed = 1;
  return s;
}

}  // namespace sievebench::bench
