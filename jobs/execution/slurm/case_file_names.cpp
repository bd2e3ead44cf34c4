#include "jobs/execution/slurm/case_file_names.h"

#include <cctype>
#include <stdexcept>

namespace sievebench::jobs::slurm {
namespace {

std::string stem(std::string_view case_key, int attempt) {
  validate_case_identity(case_key, attempt);
  return std::string(case_key) + "." + std::to_string(attempt);
}

}  // namespace

void validate_case_identity(std::string_view case_key, int attempt) {
  bool ok = !case_key.empty() && case_key.size() <= 128;
  for (char c : case_key) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  if (!ok) {
    throw std::invalid_argument("case_key '" + std::string(case_key.substr(0, 140)) +
                                "' must be 1..128 characters of [0-9A-Za-z_-]");
  }
  if (attempt < 1) throw std::invalid_argument("attempt must be >= 1 (got " + std::to_string(attempt) + ")");
}

std::string result_file_name(std::string_view case_key, int attempt) { return stem(case_key, attempt) + ".json"; }
std::string done_file_name(std::string_view case_key, int attempt) { return stem(case_key, attempt) + ".done"; }
std::string failure_file_name(std::string_view case_key, int attempt) { return stem(case_key, attempt) + ".failed"; }

}  // namespace sievebench::jobs::slurm
