#include "jobs/execution/shared_settle.h"

#include <sstream>
#include <stdexcept>

#include "solver/engine.h"
#include "solver/insertion.h"
#include "solver/saved_state.h"

namespace sievebench::jobs {
namespace {

constexpr std::size_t kGroupDigits = 12;  // of the group hash, in names and messages

std::string group_name(const std::string& hash) { return "settle group " + hash.substr(0, kGroupDigits); }

}  // namespace

solver::Scene with_shared_bed(const solver::Scene& scene, const db::ClaimedJob::Bed& bed) {
  solver::StatePacking packing;
  packing.text = bed.text;
  packing.source = group_name(bed.group_hash);
  try {
    std::istringstream in(bed.text);
    packing.state = solver::read_saved_state(in, packing.source);
  } catch (const std::exception& e) {
    throw std::runtime_error("shared bed of group " + bed.group_hash.substr(0, kGroupDigits) + ": " + e.what());
  }
  if (packing.state.phase != solver::SavedPhase::settle)
    throw std::runtime_error("shared bed of group " + bed.group_hash.substr(0, kGroupDigits) +
                             ": not saved when settling ended");
  {
    // The limit this scene's own run sets before its settle (Engine::prepare) and keeps to the end.
    solver::Engine own(scene, solver::initial_particles(scene));
    own.prepare();
    packing.state.speed_limit_m_s = own.speed_limit();
  }
  solver::Scene out = scene;
  out.particles.packing = std::move(packing);
  out.run.settle_time_s = 0.0;
  return out;
}

std::optional<std::string> unshareable_bed(const solver::Scene& scene, const solver::SavedState& bed) {
  const std::size_t placed = solver::initial_particles(scene).size();
  const std::size_t kept = static_cast<std::size_t>(bed.free_spheres) + bed.bodies.size();
  if (kept != placed) {
    return std::to_string(placed - kept) + " of " + std::to_string(placed) +
           " particles left the deck during the settle: a bed without them cannot be shared (each job's own "
           "settle would decide by its own pass plane); use \"settle\": \"own\"";
  }
  if (bed.free_spheres >= solver::kSortMinSpheres) {
    return "the bed has " + std::to_string(bed.free_spheres) + " free spheres: from " +
           std::to_string(solver::kSortMinSpheres) +
           " on the engine reorders them on a schedule that a restored bed restarts, so the jobs would not give "
           "bitwise the result of settling themselves; use \"settle\": \"own\"";
  }
  return std::nullopt;
}

}  // namespace sievebench::jobs
