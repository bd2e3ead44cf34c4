// Gauge scene G2 (BENCHMARKS.md): G1 with non-spherical fines and near-size — multi-sphere clumps.
#pragma once

#include "solver/scene.h"

namespace sievebench::bench {

// G1 (g1_scene.h) with: fines = dumbbells of two overlapping 3 mm spheres (centre distance 1.5 mm,
// sieve diameter 3 mm); near-size = regular tetrahedra of four touching equal spheres scaled to a
// sieve diameter of 4.5 mm (member diameter 4.5 mm / (1 + 1/sqrt 2) = 2.636 mm); oversize 7 mm
// spheres. Equal class masses of G1 (mass fraction 1/3 each of 100.99 g: fewer, heavier fines and
// lighter near-size particles); seeded random sequential addition (seed 1, G1's fill box) instead of
// G1's sphere CSV; dt = t_c,min/20 with t_c,min from the lightest member-sphere pair (the tetrahedra's
// 2.636 mm members). Everything else as G1.
solver::Scene g2_scene();

}  // namespace sievebench::bench
