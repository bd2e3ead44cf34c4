// Time integrators: a closed variant; each alternative provides the two half-step kernels the engine
// calls around the force evaluation (first_half before, second_half after).
#pragma once

#include <variant>

#include "solver/integrate/velocity_verlet.h"

namespace sievebench::solver {

using Integrator = std::variant<VelocityVerlet>;

}  // namespace sievebench::solver
