// The run function: RunResult run(const Scene&, const RunHooks&).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "solver/result.h"
#include "solver/scene.h"

namespace sievebench::solver {

// A problem found in a scene (the one problem type of solver and jobs; jobs/io/problem.h).
// `pointer` is the RFC 6901 JSON Pointer of the offending field in the scene JSON layout of
// jobs/documents/scene_json.h (e.g. "/run/time_step"; "" = the whole document), `message` says what
// is wrong. `context` is empty for a plain document; for a case expanded from a sweep it names the
// case (its axis values and seed), and `pointer` then points into that case's scene.
struct Problem {
  Problem() = default;
  Problem(std::string pointer_, std::string message_, std::string context_ = {})
      : pointer(std::move(pointer_)), message(std::move(message_)), context(std::move(context_)) {}
  std::string pointer;
  std::string message;
  std::string context;
  bool operator==(const Problem&) const = default;
};

// Thrown by run() when the scene is invalid; carries every problem at once.
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<Problem> problems);
  const std::vector<Problem>& problems() const { return problems_; }

 private:
  std::vector<Problem> problems_;
};

// Physical validation (values the JSON layer cannot judge alone): positive sizes, restitution in
// (0, 1], a time step not above the smallest contact time unless allowed, particles that fit the box,
// an output interval of at least one step, ... Returns all problems; empty means runnable.
std::vector<Problem> validate(const Scene& scene);

enum class Phase { settle, vibrate };

struct Progress {
  Phase phase = Phase::settle;
  double t_s = 0.0;         // settle: from -settle_time_s to 0; vibrate: 0 .. simulated_time_s
  double t_end_s = 0.0;     // end of the current phase
  double fraction = 0.0;    // overall progress in [0, 1] (settle + vibrate steps)
  std::int64_t step = 0;
  int particles_in_simulation = 0;
};

// Positions of every sphere still in the simulation, for snapshots (VTK) at output times; clump
// member spheres appear individually and carry their clump's id and class.
struct Frame {
  double t_s = 0.0;
  std::vector<int> id;
  std::vector<int> size_class;
  std::vector<double> radius_m;
  std::vector<double> x_m, y_m, z_m;      // deck-at-rest frame
  std::vector<double> vx_m_s, vy_m_s, vz_m_s;
  std::vector<double> wx_rad_s, wy_rad_s, wz_rad_s;  // angular velocity (clump members: the body's)
  // Orientation as a unit quaternion (w, x, y, z) body-to-deck frame: a clump member carries its
  // body's, a free sphere the identity (its own rotation is not tracked, only its spin).
  std::vector<double> qw, qx, qy, qz;
};

struct RunHooks {
  // Called about every `progress_every_steps` steps; returning false stops the run
  // (StopReason::stopped_by_hook, results so far kept).
  std::function<bool(const Progress&)> on_progress;
  std::int64_t progress_every_steps = 2000;
  // Called at every output time of the vibrated phase when set (costly: copies the state).
  std::function<void(const Frame&)> on_frame;
  // Saved beds: called once with the engine state (scene.h SavedState) at `save_state_at_s`:
  // 0 = when settling ends (before the blanking plate is removed), > 0 = after the vibrated step
  // nearest that time. A scene with a "state" packing continues from such a state.
  std::function<void(const SavedState&)> on_state;
  double save_state_at_s = 0.0;
};

class Engine;

// The frame of the engine's current state at time t_s (what on_frame receives). Clump members get
// their body's velocity field, v_i = V + w x (x_i - X).
Frame capture_frame(const Engine& engine, double t_s);

// Runs settle + vibration. Throws SceneError if validate() finds problems; otherwise never throws
// for physical reasons: blow-ups end with StopReason::unstable and an Instability record.
RunResult run(const Scene& scene, const RunHooks& hooks = {});

}  // namespace sievebench::solver
