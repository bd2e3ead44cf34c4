// Shared settle, the solver side (docs/shared-settle.md): what makes a job started from its group's
// bed bitwise the job that settles itself.
//
// The settle of a group (run_settle_attempt, jobs/execution/attempt.h) runs one member's scene; the
// group key (jobs/documents/settle_group.h) leaves out the motion, which the engine reads during the
// settle only for two thresholds:
//   * the speed limit of the instability check (solver/engine.h: 10 (V_deck,peak + sqrt(2 g H) +
//     v_0,max)), which the bed carries (SavedState::speed_limit_m_s). The group settles with its
//     member of lowest deck speed (settle_records, jobs/documents/sweep_spec.h), so a settle that
//     passes the check passes it for every member; with_shared_bed puts the job's own limit into the
//     bed, so the vibrated stage checks what the job's own run checks.
//   * the pass plane, below the deck underside: the closed blanking plate keeps every particle above
//     it, and unshareable_bed refuses a bed that lost a particle during the settle.
#pragma once

#include <optional>
#include <string>

#include "db/records.h"
#include "solver/scene.h"

namespace sievebench::jobs {

// `scene` (a member of the bed's group) starting from `bed`: packing = the bed (a settle-phase
// solver::StatePacking, source "settle group <hash>"), settle_time_s = 0, the bed's speed limit
// replaced by the one this scene's own run uses (an Engine built from its initial particles,
// prepared). std::runtime_error "shared bed of group <hash>: ..." if the bed text cannot be read.
solver::Scene with_shared_bed(const solver::Scene& scene, const db::ClaimedJob::Bed& bed);

// Why the bed of a settle of `scene` cannot be shared (nullopt: it can): a particle left during the
// settle (the bed must hold every initial particle), or so many free spheres that the engine
// reorders them (solver/engine.h kSortMinSpheres: the schedule counts neighbour-list builds from
// the start of a run, which a restored bed restarts, so the summation order, hence the bits, would
// differ from the job's own run).
std::optional<std::string> unshareable_bed(const solver::Scene& scene, const solver::SavedState& bed);

}  // namespace sievebench::jobs
