// Names of the per-case files a task writes into the result directory. The case key becomes part of
// a file name, so it is restricted to [0-9A-Za-z_-] (the queue's keys are hex SHA-256 digests).
#pragma once

#include <string>
#include <string_view>

namespace sievebench::jobs::slurm {

// Throws std::invalid_argument unless case_key is 1..128 characters of [0-9A-Za-z_-] and attempt >= 1.
void validate_case_identity(std::string_view case_key, int attempt);

std::string result_file_name(std::string_view case_key, int attempt);      // "<key>.<attempt>.json"
std::string done_file_name(std::string_view case_key, int attempt);        // "<key>.<attempt>.done"
std::string failure_file_name(std::string_view case_key, int attempt);     // "<key>.<attempt>.failed"

}  // namespace sievebench::jobs::slurm
