// Shared settle (docs/shared-settle.md): the packing group of a scene, i.e. the scenes whose settle
// stage is bitwise the same, so that one settle serves them all.
//
// What the settle reads (solver/simulation.cpp run(), solver/engine.cpp): the particles (classes,
// density, total mass, packing and, for a random packing, the seed), the material (contact laws and
// so the time step), the deck geometry and inclination, gravity, and of /run: settle_time_s,
// time_step, allow_unsafe_time_step, neighbor_skin_m, deletion_depth_m, integrator, resolution,
// seed. The group key is the hash of the canonical scene (scene_to_json) without the fields it does
// not read, kSettleUnreadPointers:
//   /name                   not given to the solver
//   /motion                 the deck rests during the settle; the engine reads the motion only for
//                           the pass plane (below the deck underside, which the closed blanking plate
//                           keeps every particle above) and the speed limit of the instability check
//                           (a threshold, no force): see shared_settle_scene / with_shared_bed
//                           (jobs/execution/shared_settle.h) for how both are kept exact
//   /run/simulated_time_s   length of the vibrated stage (and the progress fraction)
//   /run/output_interval_s  sampling of the vibrated stage
//   /run/threads            any thread count gives bitwise the same state (docs/threading.md)
//   /output                 residuals per sieve interval, sampled in the vibrated stage
// tests/jobs/documents/settle_group_test.cpp runs the settle with each of these changed and
// compares the saved beds bit for bit.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/scene.h"
#include "solver/simulation.h"

namespace sievebench::jobs {

// The sweep key "settle": "own" (default: each job settles itself) | "shared".
enum class SettleMode { own, shared };
struct SettleModeRow {
  SettleMode mode;
  std::string_view keyword;
};
inline constexpr std::array<SettleModeRow, 2> kSettleModes{{{SettleMode::own, "own"}, {SettleMode::shared, "shared"}}};
std::optional<SettleMode> parse_settle_mode(std::string_view keyword);
std::string_view keyword_of(SettleMode mode);

inline constexpr std::array<std::string_view, 6> kSettleUnreadPointers{
    "/name", "/motion", "/run/simulated_time_s", "/run/output_interval_s", "/run/threads", "/output"};

// The canonical scene without kSettleUnreadPointers.
nlohmann::json settle_group_scene(const nlohmann::json& canonical_scene);
// SHA-256 (hex) of canonical_dump(settle_group_scene(canonical_scene)), tagged with the format.
std::string settle_group_key(const nlohmann::json& canonical_scene);

// Why `scene` cannot start from a shared bed and give bitwise the run that settles itself (empty:
// it can), each at its scene pointer: an automatic resolution (chosen per job after the job's own
// pilot), an integrator whose memory a restored bed restarts (Engine::restore_state: only
// velocity_verlet, forward_euler and symplectic_euler continue bitwise), no settle to share
// (settle_time_s = 0, a bed saved during vibration).
std::vector<solver::Problem> shared_settle_problems(const solver::Scene& scene);

}  // namespace sievebench::jobs
