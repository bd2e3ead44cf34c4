// Built-in example scene and demo sweep (`sievebench scene --example`, `sievebench demo`).
#pragma once

#include <nlohmann/json.hpp>

namespace sievebench::jobs {

// A small G1-like bed for trying the tool: three sphere classes (3, 4.5 and 7 mm: undersize,
// near-size and oversize for the 5 mm square apertures) on a 30 x 30 mm punched plate, G1 contact
// law, linear 25 Hz / 2 mm / 45 deg stroke; 0.15 s settling, 1 s vibration (about 170k steps of
// 170 particles). Sized to run in a few seconds on one core; most fines pass within the second.
nlohmann::json example_scene_json();

// The demo sweep over the example scene: frequency x amplitude grid with two replicate seeds,
// sized to finish in a few minutes on two cores.
nlohmann::json demo_sweep_json();

}  // namespace sievebench::jobs
