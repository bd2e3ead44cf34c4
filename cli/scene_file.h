// Reading a scene document from a file for the CLI: JSON syntax and scene problems are reported
// together with the file name and each problem's JSON Pointer.
#pragma once

#include <filesystem>
#include <string>

#include "solver/scene.h"

namespace sievebench::cli {

std::string read_text_file(const std::filesystem::path& path);

// Parses and validates; throws jobs::ProblemsError (all problems) or std::runtime_error (I/O).
// CSV packing paths are resolved against the file's directory.
solver::Scene load_scene_file(const std::filesystem::path& path);

}  // namespace sievebench::cli
