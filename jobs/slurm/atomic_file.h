// Files that appear complete or not at all on a shared filesystem: write a temporary name, fsync,
// rename over the final name (atomic within one directory, POSIX rename(2)), fsync the directory.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace sievebench::jobs::slurm {

// Writes `content` to `tmp_path`, fsyncs it, renames it to `final_path` and fsyncs the directory.
// `tmp_path` must be in the same directory as `final_path`; empty = final_path + ".tmp".
// Throws std::system_error naming the path on any failure (the temporary file is removed).
void write_file_atomic(const std::filesystem::path& final_path, std::string_view content,
                       const std::filesystem::path& tmp_path = {});

// The whole file, or nullopt if it does not exist. Throws std::system_error for other read errors.
std::optional<std::string> read_file_if_exists(const std::filesystem::path& path);

}  // namespace sievebench::jobs::slurm
