// Sanity warnings of a scene (implemented in solver/validate.cpp beside validate()).
#pragma once

#include <vector>

#include "solver/scene.h"
#include "solver/simulation.h"

namespace sievebench::solver {

// Warnings for a valid scene (empty if validate() finds problems): values that are possible but
// usually a unit slip or too soft a contact: a throw number above 10, a deck path semi-axis above
// 10 % of the deck length, a peak contact overlap above 5 % of the radius at the expected impact
// speed (linear law; validate.cpp has the formulas). The run goes ahead; the CLI prints them
// (scene --check, submit, simulate). Each has the JSON Pointer of the field to look at.
std::vector<Problem> sanity_warnings(const Scene& scene);

}  // namespace sievebench::solver
