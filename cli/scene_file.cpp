#include "cli/scene_file.h"

#include <utility>
#include <vector>

#include "jobs/io/input_file.h"
#include "jobs/io/problem.h"
#include "jobs/documents/scene_json.h"
#include "solver/sanity.h"

namespace sievebench::cli {

solver::Scene load_scene_file(const std::filesystem::path& path) {
  jobs::ParseOptions options;
  options.base_dir = path.parent_path();
  const std::string text = jobs::read_input_file(path, "scene", jobs::kMaxJsonInputBytes);
  try {
    return jobs::parse_scene_text(text, options);
  } catch (const jobs::ProblemsError& e) {
    std::vector<jobs::Problem> named = e.problems();
    for (jobs::Problem& p : named) {
      if (p.context.empty()) p.context = path.string();
    }
    throw jobs::ProblemsError(std::move(named));
  }
}

std::size_t print_scene_warnings(const solver::Scene& scene, const std::string& context, std::ostream& err) {
  const std::vector<solver::Problem> warnings = solver::sanity_warnings(scene);
  for (const solver::Problem& w : warnings) err << "warning: " << context << ": " << w.pointer << ": " << w.message << "\n";
  return warnings.size();
}

}  // namespace sievebench::cli
