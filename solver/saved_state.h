// Saved-bed files (scene.h SavedState): a versioned, line-oriented text format with round-trip
// doubles (shortest decimal that reads back to the same bits, std::to_chars), so that a bed saved
// by `simulate --save-state` continues bitwise (Engine::restore_state).
//
// Format `sievebench-state 2` (one record per line, fields separated by single spaces):
//   sievebench-state 2
//   phase settle|vibrate
//   step S                      vibrated steps done (0 for settle)
//   t_s T, dt_s DT, speed_limit_m_s V, max_overlap_ratio R      (one per line, key then value)
//   classes N                   then N lines: class INITIAL_COUNT INITIAL_MASS_KG NAME
//                               (NAME percent-encoded: bytes <= 0x20, '%' and >= 0x7f as %XX)
//   intervals K                 then K lines: interval CLASS LOWER_M UPPER_M INITIAL_COUNT
//                               INITIAL_MASS_KG (the load of each sieve interval at t = 0; K = 0
//                               unless the phase is vibrate and the scene has sieve intervals)
//   spheres N N_FREE            then N lines: s ID CLASS BODY RADIUS_M x(3) v(3) omega(3) force(3)
//                               torque(3) x_build(3) ON_DECK DECK_ONSETS N_WALLS {FEATURE h(3)}*
//   bodies M                    then M lines: b ID CLASS DIAMETER_M x(3) q(4: w x y z) rot(9, row
//                               major) v(3) L(3) omega(3) force(3) torque(3) ON_DECK DECK_ONSETS
//   pairs P                     then P lines: c I J h(3)   (0-based sphere indices, I < J, ascending)
//   end
// Units SI (m, m/s, rad/s, N, N m, kg m^2/s), deck-at-rest frame. Version 1 files (no `intervals`
// record, everything else the same) are read too.
//
// read_saved_state checks the structure (version, keywords, counts, index ranges, finite numbers,
// body/member layout) and throws std::runtime_error "SOURCE:LINE: what was expected", never quoting
// the line (the file may be any file the user named).
#pragma once

#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "solver/scene.h"

namespace sievebench::solver {

inline constexpr int kSavedStateVersion = 2;
inline constexpr int kOldestSavedStateVersion = 1;  // still read: version 2 without `intervals`

void write_saved_state(const SavedState& state, std::ostream& out);
SavedState read_saved_state(std::istream& in, const std::string& source_name);

// The particles an Engine must be built from to restore `state`: free spheres in file order, then
// the clumps in file order (the Engine's own layout), with positions, orientations and velocities.
std::vector<PlacedParticle> saved_state_particles(const SavedState& state);

}  // namespace sievebench::solver
