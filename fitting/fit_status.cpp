#include "fitting/fit_status.h"

namespace sievebench::fitting {

std::string_view to_string(FitStatus s) {
  switch (s) {
    case FitStatus::ok: return "ok";
    case FitStatus::at_bound: return "at_bound";
    case FitStatus::ambiguous: return "ambiguous";
    case FitStatus::poor_fit: return "poor_fit";
    case FitStatus::not_converged: return "not_converged";
    case FitStatus::eval_failed: return "eval_failed";
    case FitStatus::too_few_points: return "too_few_points";
    case FitStatus::bad_input: return "bad_input";
    case FitStatus::no_passage: return "no_passage";
    case FitStatus::instant_passage: return "instant_passage";
    case FitStatus::non_monotone: return "non_monotone";
  }
  return "unknown";
}

}  // namespace sievebench::fitting
