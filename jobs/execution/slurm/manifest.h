// Task manifest: what one Slurm array task runs. Written by the service at submit time into the
// shared directory; `sievebench run-task MANIFEST` reads it on the compute node (never the DB).
//
// JSON: {"format_version": 2, "batch_id": "...", "task_index": 3, "result_dir": "<batch>/results",
//        "cases": [{"job_id": 17, "attempt": 1, "case_key": "ab12...", "time_limit_s": 600.0,
//                   "scene": {<scene JSON, jobs/documents/scene_json.h layout>}}, ...]}
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sievebench::jobs::slurm {

inline constexpr int kManifestFormatVersion = 2;

struct ManifestCase {
  std::int64_t job_id = 0;     // queue job id (the DB row), echoed into the result file
  int attempt = 1;             // queue attempt number (fencing key together with job_id)
  std::string case_key;        // content hash of the case; names its result files
  double time_limit_s = 0.0;   // wall-clock budget of this case inside the task (> 0)
  nlohmann::json scene;        // the case's scene document (validated by run-task, not here)
};

struct TaskManifest {
  std::string batch_id;        // the submission this task belongs to (also the Slurm job name)
  int task_index = 0;          // task number within the batch (chunk offset + SLURM_ARRAY_TASK_ID)
  // Directory for the case result files, relative to the shared directory (run-task --shared-dir):
  // no absolute path, no empty, "." or ".." component (validate_result_dir).
  std::string result_dir;
  std::vector<ManifestCase> cases;
};

nlohmann::json manifest_to_json(const TaskManifest& manifest);

// Strict: wrong format_version, missing/unknown/mistyped fields, an empty case list, a result_dir
// that validate_result_dir refuses, an invalid case key or attempt, duplicate (case_key, attempt),
// time_limit_s <= 0, or a scene that is not an object throw FormatError with the field's JSON Pointer.
TaskManifest manifest_from_json(const nlohmann::json& value);

// Empty when `result_dir` is a relative path of plain names ("b1/results"), else why not (absolute,
// empty, "." or ".." component, NUL byte).
std::string validate_result_dir(const std::string& result_dir);

// The result directory of a manifest inside `shared_dir`, created if missing, as an absolute path
// below shared_dir's canonical path. Every component of result_dir is walked without following
// links: a symbolic link, or anything else that is not a directory, is refused (std::runtime_error
// naming it) before anything is written; so is a shared_dir that is not an existing directory.
std::filesystem::path confined_result_dir(const std::filesystem::path& shared_dir, const std::string& result_dir);

// "task_<index>.json" (the batch script derives the same name from the array index).
std::string manifest_file_name(int task_index);

// Atomic write (tmp + fsync + rename). Validates first (same rules as manifest_from_json).
void write_manifest(const std::filesystem::path& path, const TaskManifest& manifest);

// Throws FormatError for unparsable or invalid content (pointer "" for a JSON syntax error),
// std::system_error if the file cannot be read, std::runtime_error if it does not exist.
TaskManifest read_manifest(const std::filesystem::path& path);

}  // namespace sievebench::jobs::slurm
