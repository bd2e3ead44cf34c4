// Reading a scene document from a file for the CLI: JSON syntax and scene problems are reported
// together with the file name and each problem's JSON Pointer.
#pragma once

#include <cstddef>
#include <filesystem>
#include <ostream>
#include <string>

#include "solver/scene.h"

namespace sievebench::cli {

// Reads (jobs/io/input_file.h: a regular file of at most kMaxJsonInputBytes), parses and validates;
// throws jobs::ProblemsError (all problems) or jobs::InputFileError. CSV packing paths are
// resolved against the file's directory.
solver::Scene load_scene_file(const std::filesystem::path& path);

// solver::sanity_warnings of the scene, one line each on `err`: "warning: <context>: <pointer>:
// <message>". Returns how many.
std::size_t print_scene_warnings(const solver::Scene& scene, const std::string& context, std::ostream& err);

}  // namespace sievebench::cli
