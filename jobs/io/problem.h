// Problem lists for user input: every problem found in a document, each located by a JSON Pointer.
//
// Contract: parsers collect ALL problems of a document before failing, then throw one ProblemsError;
// nothing is changed when a document has problems. A Problem is solver::Problem (solver/simulation.h:
// pointer, message, context), so that the solver's physical validation and the document parsers
// report in one type.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "solver/simulation.h"

namespace sievebench::jobs {

using solver::Problem;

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

// The first problem of a strict read (ReadPolicy::throw_first, jobs/io/json_reader.h), e.g. of a file
// this program wrote itself (Slurm manifests, result files): what() is "<pointer>: <detail>"
// ("(document)" for the root pointer "").
class FormatError : public std::runtime_error {
 public:
  FormatError(std::string pointer, std::string detail);
  const std::string& pointer() const { return pointer_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string pointer_;
  std::string detail_;
};

// RFC 6901 escaping of one reference token ("~" -> "~0", "/" -> "~1").
std::string escape_pointer_token(std::string_view token);

}  // namespace sievebench::jobs
