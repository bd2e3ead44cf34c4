// Writing output files so that they appear complete or not at all, and never through a planted
// link: the one writer of every file the program creates (CSV exports, charts, VTK frames, LIGGGHTS
// input, Slurm manifests and result files).
//
// write_file_atomic(path, ...) by what `path` is when it is called (lstat, links not followed):
//   * a new path, a regular file, or a symbolic link: the content goes to a temporary file created
//     exclusively in the same directory (`.<name>.<random>.tmp`, O_CREAT|O_EXCL|O_NOFOLLOW|O_CLOEXEC,
//     so a link planted under any name is never followed), is fsynced, renamed over `path` (POSIX
//     rename(2): atomic within a directory; a link at `path` is replaced, its target untouched) and the
//     directory is fsynced. A replaced regular file keeps its permission bits; a new one gets
//     0644 & ~umask.
//   * "-" or an existing FIFO: written directly (no temporary, no rename) when `special` is
//     SpecialTargets::stream (the --out options of the CLI); refused with SpecialTargets::refuse.
//   * a directory, a device or a socket: refused with a message naming the path and what it is;
//     nothing is created.
// On any failure the temporary file is removed and the previous content of `path` is unchanged.
// Errors: std::runtime_error naming the path (std::system_error, also a runtime_error, for a
// failing system call, with its errno).
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace sievebench::jobs {

// What write_file_atomic does with "-" (standard output) and an existing FIFO.
enum class SpecialTargets {
  refuse,  // only regular files: files the program itself names (results, manifests, charts)
  stream,  // write them directly: user-given output paths (`--out -`, `--out /path/to/fifo`)
};

// Writes what `fill` writes to the stream (an exception from `fill` aborts the write: nothing is
// renamed, the temporary is removed, the exception propagates).
void write_file_atomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& fill,
                       SpecialTargets special = SpecialTargets::refuse);

void write_file_atomic(const std::filesystem::path& path, std::string_view content,
                       SpecialTargets special = SpecialTargets::refuse);

// Moves the complete file `staged` (a regular file in the same file system, e.g. written by a child
// process into a private directory) to `path` with the same rules as write_file_atomic for
// SpecialTargets::refuse, then fsyncs the directory. `staged` is removed on failure.
void install_file_atomic(const std::filesystem::path& staged, const std::filesystem::path& path);

}  // namespace sievebench::jobs
