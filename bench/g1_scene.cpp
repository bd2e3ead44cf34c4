#include "bench/g1_scene.h"

#include <numbers>
#include <sstream>

#include "bench/g1_packing_data.h"
#include "solver/packing_csv.h"

namespace sievebench::bench {

solver::Scene g1_scene() {
  using namespace solver;
  Scene s;
  s.name = "G1";
  auto cls = [](const char* name, double d, int n) {
    SizeClass c;
    c.name = name;
    c.diameter_m = d;
    c.count = n;
    return c;
  };
  s.particles.classes = {cls("fines", 3.0e-3, 953), cls("near", 4.5e-3, 282), cls("over", 7.0e-3, 75)};
  s.particles.density_kg_m3 = 2500.0;
  std::istringstream csv(kG1PackingCsv);
  s.particles.packing = read_packing_csv(csv, "bench/data/G1_packing.csv");

  ContactParams c;
  c.restitution = 0.5;
  c.friction = 0.5;
  c.rolling_friction = 0.0;
  c.law = LinearSpringParams{1.0e4, std::nullopt, 2.0 / 7.0};
  s.material.particle_particle = c;
  s.material.particle_wall = c;
  s.material.clip_attractive_normal_force = false;

  s.deck.length_m = 0.06;
  s.deck.width_m = 0.06;
  s.deck.thickness_m = 1.0e-3;
  s.deck.inclination_rad = 0.0;
  s.deck.side_wall_height_m = 0.04;
  s.deck.surface = PunchedPlate{5.0e-3, 1.0e-3, HoleShape::square, 0.0};

  s.motion = LinearMotion{25.0, 2.0e-3, std::numbers::pi / 4.0};

  s.run.settle_time_s = 0.3;
  s.run.simulated_time_s = 3.0;
  s.run.output_interval_s = 0.01;
  s.run.time_step = FixedTimeStep{6.76133e-6};
  s.run.seed = 1;
  s.gravity_m_s2 = 9.81;
  return s;
}

const std::vector<BandPoint>& g1_reference_band() {
  static const std::vector<BandPoint> band = {
      {0.25, {0.755, 0.887, 1.0}, {0.731, 0.879, 1.0}, {0.787, 0.901, 1.0}},
      {0.5, {0.537, 0.762, 1.0}, {0.530, 0.752, 1.0}, {0.554, 0.770, 1.0}},
      {1.0, {0.253, 0.500, 1.0}, {0.237, 0.479, 1.0}, {0.280, 0.528, 1.0}},
      {1.5, {0.097, 0.287, 1.0}, {0.076, 0.262, 1.0}, {0.106, 0.330, 1.0}},
      {2.0, {0.029, 0.147, 1.0}, {0.021, 0.124, 1.0}, {0.038, 0.177, 1.0}},
      {3.0, {0.004, 0.051, 1.0}, {0.002, 0.032, 1.0}, {0.005, 0.075, 1.0}},
  };
  return band;
}

}  // namespace sievebench::bench
