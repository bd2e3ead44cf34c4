// Reading an input file named by a user or found in a shared directory: the one reader of every
// file the program takes in (scene and sweep JSON, base_file, packing CSV, fit-csv and pareto CSV,
// Slurm manifests, result files and markers).
//
// Contract: only a regular file is read, whole, and at most `max_bytes` of it. The file is opened
// with O_NONBLOCK (so opening a FIFO never blocks), then fstat decides: a directory, a FIFO, a
// device or a socket is refused without reading a byte; so is a file larger than `max_bytes` (also
// one that grows past it while being read). Symbolic links to regular files are followed (reading
// through a link writes nothing). Errors are InputFileError naming the kind of file and its path,
// never its content.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sievebench::jobs {

// Size limits per kind of input (README "Input files").
inline constexpr std::size_t kMiB = 1024 * 1024;
inline constexpr std::size_t kMaxJsonInputBytes = 16 * kMiB;    // scene, sweep and base_file documents
inline constexpr std::size_t kMaxCsvInputBytes = 64 * kMiB;     // packing CSV, fit-csv, chart pareto --csv
inline constexpr std::size_t kMaxSharedFileBytes = 256 * kMiB;  // manifests and result files of run-task

class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What a stat(2) st_mode is, for messages: "a directory", "a FIFO", "a character device", "a block
// device", "a socket", else "not a regular file" (also used by jobs/io/atomic_file.h).
const char* file_type_text(unsigned st_mode);

// `kind` names the file in messages, e.g. "packing CSV": "packing CSV 'x.csv' is a FIFO, not a
// regular file". Throws InputFileError for every failure (missing file included).
std::string read_input_file(const std::filesystem::path& path, std::string_view kind, std::size_t max_bytes);

// As read_input_file, nullopt when the path does not exist (ENOENT).
std::optional<std::string> read_input_file_if_exists(const std::filesystem::path& path, std::string_view kind,
                                                     std::size_t max_bytes);

}  // namespace sievebench::jobs
