// Gauge scene G1 (BENCHMARKS.md; LIGGGHTS 3.8.0 reference band): small batch vibrating screen,
// 1310 spheres of three classes on a 60 x 60 mm punched plate, 3 s of linear vibration.
#pragma once

#include <array>
#include <vector>

#include "solver/scene.h"

namespace sievebench::bench {

// G1 as specified: classes fines 3.0 mm (953), near 4.5 mm (282), over 7.0 mm (75), rho 2500;
// k_n = 1e4 N/m, e = 0.5, mu = 0.5, k_t/k_n = 2/7, no rolling resistance, no clipping (both pair
// kinds); punched plate 1.0 mm thick, 5.0 mm square holes at 6 mm pitch; side walls 40 mm; linear
// motion 25 Hz, 2 mm, 45 deg; settle 0.3 s, vibrate 3.0 s, output every 0.01 s,
// dt = 6.76133e-6 s (t_c,min/20); imported packing of the reference.
solver::Scene g1_scene();

// Reference band (docs/G1.md): mean [min, max] of the remaining mass fraction over 4 LIGGGHTS runs.
struct BandPoint {
  double t_s;
  std::array<double, 3> mean, lo, hi;  // fines, near, over
};
const std::vector<BandPoint>& g1_reference_band();

}  // namespace sievebench::bench
