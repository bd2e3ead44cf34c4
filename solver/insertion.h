// Initial bed: the particles of a scene before settling (deck frame, SI).
#pragma once

#include <cstdint>
#include <vector>

#include "solver/scene.h"

namespace sievebench::solver {

// Particle count of each class: `count`, or round(mass_fraction * total_mass / particle mass) for
// random packings; for imported packings the number of imported particles of the class.
std::vector<int> class_counts(const Scene& scene);

// Imported packings are returned as given. RandomPacking: random sequential addition with the
// run seed, classes in order of decreasing diameter (stable for equal diameters), ids 1..N in
// placement order; each centre uniform in x in [-L/2 + r + g, L/2 - r - g], y likewise,
// z in [z_min + r, z_max - r]; a candidate closer than r_i + r_j + g to a placed particle is
// rejected. Clumps: a uniformly random orientation (Shoemake quaternion, 3 uniforms), then the
// centre of mass uniform in the box shrunk by the oriented body's axis-aligned extents (+ g at the
// side walls), and the same test for every member sphere against every placed sphere or member. Throws SceneError at "/particles/packing" when a particle cannot be placed within
// max_attempts_per_particle attempts. Deterministic for (scene, seed).
std::vector<PlacedParticle> initial_particles(const Scene& scene);

// Uniform double in [0, 1) from the top 53 bits of a 64-bit word (portable, unlike
// std::uniform_real_distribution).
inline double unit_uniform(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace sievebench::solver
