#include "jobs/io/problem.h"

#include <sstream>

namespace sievebench::jobs {
namespace {

std::string format_all(const std::vector<Problem>& problems) {
  std::ostringstream out;
  out << problems.size() << (problems.size() == 1 ? " problem" : " problems");
  std::size_t shown = 0;
  for (const Problem& p : problems) {
    if (shown == ProblemsError::kMaxProblemsInMessage) {
      out << "\n  ... and " << (problems.size() - shown) << " more";
      break;
    }
    out << "\n  " << format_problem(p);
    ++shown;
  }
  return out.str();
}

}  // namespace

std::string format_problem(const Problem& problem) {
  std::string out;
  if (!problem.context.empty()) out += problem.context + ": ";
  out += problem.pointer.empty() ? std::string("(document)") : problem.pointer;
  out += ": ";
  out += problem.message;
  return out;
}

ProblemsError::ProblemsError(std::vector<Problem> problems)
    : std::runtime_error(format_all(problems)), problems_(std::move(problems)) {}

FormatError::FormatError(std::string pointer, std::string detail)
    : std::runtime_error((pointer.empty() ? std::string("(document)") : pointer) + ": " + detail),
      pointer_(std::move(pointer)),
      detail_(std::move(detail)) {}

std::string escape_pointer_token(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace sievebench::jobs
