// Reading a scene document from a file for the CLI: JSON syntax and scene problems are reported
// together with the file name and each problem's JSON Pointer.
#pragma once

#include <filesystem>
#include <string>

#include "solver/scene.h"

namespace sievebench::cli {

// Reads (jobs/io/input_file.h: a regular file of at most kMaxJsonInputBytes), parses and validates;
// throws jobs::ProblemsError (all problems) or jobs::InputFileError. CSV packing paths are
// resolved against the file's directory.
solver::Scene load_scene_file(const std::filesystem::path& path);

}  // namespace sievebench::cli
