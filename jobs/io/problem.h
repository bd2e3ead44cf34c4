// Problem lists for user input: every problem found in a document, each located by a JSON Pointer.
//
// Contract: parsers collect ALL problems of a document before failing, then throw one ProblemsError;
// nothing is changed when a document has problems. `pointer` is an RFC 6901 JSON Pointer into the
// document being read ("" = the whole document). `context` is empty for a plain document; for a case
// expanded from a sweep it names the case (its axis values and seed), and `pointer` then points into
// that case's scene.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "solver/simulation.h"

namespace sievebench::jobs {

struct Problem {
  std::string pointer;
  std::string message;
  std::string context;
};

// "context: pointer: message" (parts left out when empty; the root pointer is written as "(document)").
std::string format_problem(const Problem& problem);

// Thrown with every problem of a document; what() lists them one per line (at most
// kMaxProblemsInMessage, then a count of the rest); problems() always has all of them.
class ProblemsError : public std::runtime_error {
 public:
  static constexpr std::size_t kMaxProblemsInMessage = 20;
  explicit ProblemsError(std::vector<Problem> problems);
  const std::vector<Problem>& problems() const { return problems_; }

 private:
  std::vector<Problem> problems_;
};

// solver::validate reports paths already in the scene JSON layout; this only renames the field.
std::vector<Problem> from_solver_problems(const std::vector<solver::Problem>& problems,
                                          const std::string& context = {});

// RFC 6901 escaping of one reference token ("~" -> "~0", "/" -> "~1").
std::string escape_pointer_token(std::string_view token);

}  // namespace sievebench::jobs
