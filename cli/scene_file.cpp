#include "cli/scene_file.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "jobs/scene_json.h"

namespace sievebench::cli {

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

solver::Scene load_scene_file(const std::filesystem::path& path) {
  jobs::ParseOptions options;
  options.base_dir = path.parent_path();
  return jobs::parse_scene_text(read_text_file(path), options);
}

}  // namespace sievebench::cli
