#include "jobs/documents/settle_group.h"

#include <variant>

#include "jobs/io/canonical.h"

namespace sievebench::jobs {
namespace {

// Changes whenever the set of removed fields or the layout of the group scene changes, so that a
// bed stored under an older rule is never taken for a newer one.
constexpr std::string_view kGroupKeyTag = "sievebench-settle-group 1";

// Schemes whose state after Engine::restore_state steps on bitwise as the uninterrupted run
// (solver/engine.h): those without memory beyond the saved arrays.
bool restores_bitwise(solver::IntegratorKind kind) {
  switch (kind) {
    case solver::IntegratorKind::velocity_verlet:
    case solver::IntegratorKind::forward_euler:
    case solver::IntegratorKind::symplectic_euler: return true;
    case solver::IntegratorKind::verlet_corrected:
    case solver::IntegratorKind::verlet_extrapolated:
    case solver::IntegratorKind::gear5: return false;
  }
  return false;
}

}  // namespace

std::optional<SettleMode> parse_settle_mode(std::string_view keyword) {
  for (const SettleModeRow& row : kSettleModes) {
    if (row.keyword == keyword) return row.mode;
  }
  return std::nullopt;
}

std::string_view keyword_of(SettleMode mode) {
  for (const SettleModeRow& row : kSettleModes) {
    if (row.mode == mode) return row.keyword;
  }
  return "?";
}

nlohmann::json settle_group_scene(const nlohmann::json& canonical_scene) {
  nlohmann::json out = canonical_scene;
  for (std::string_view pointer : kSettleUnreadPointers) {
    const nlohmann::json::json_pointer p{std::string(pointer)};
    if (!out.contains(p)) continue;
    out.at(p.parent_pointer()).erase(p.back());
  }
  return out;
}

std::string settle_group_key(const nlohmann::json& canonical_scene) {
  return sha256_hex(std::string(kGroupKeyTag) + "\n" + canonical_dump(settle_group_scene(canonical_scene)));
}

std::vector<solver::Problem> shared_settle_problems(const solver::Scene& scene) {
  std::vector<solver::Problem> out;
  const std::string why = "\"settle\": \"shared\" ";
  if (scene.run.resolution) {
    out.push_back({"/run/resolution", why + "needs a fixed resolution: an automatic one is chosen per job after "
                                            "its own pilot, so the jobs would not share a settle"});
  }
  if (!restores_bitwise(scene.run.integrator)) {
    out.push_back({"/run/integrator",
                   why + "needs an integrator that continues a restored bed bitwise (velocity_verlet, forward_euler, "
                         "symplectic_euler); this one restarts its memory there, so a job would not give the "
                         "result of settling itself"});
  }
  if (!(scene.run.settle_time_s > 0.0)) {
    out.push_back({"/run/settle_time_s", why + "needs a settle: settle_time_s is 0"});
  }
  if (const auto* state = std::get_if<solver::StatePacking>(&scene.particles.packing);
      state && state->state.phase == solver::SavedPhase::vibrate) {
    out.push_back({"/particles/packing", why + "needs a settle: a bed saved during vibration continues without one"});
  }
  return out;
}

}  // namespace sievebench::jobs
