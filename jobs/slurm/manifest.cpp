#include "jobs/slurm/manifest.h"

#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "jobs/slurm/atomic_file.h"
#include "jobs/slurm/case_file_names.h"
#include "jobs/slurm/json_reader.h"

namespace sievebench::jobs::slurm {

nlohmann::json manifest_to_json(const TaskManifest& m) {
  nlohmann::json cases = nlohmann::json::array();
  for (const auto& c : m.cases) {
    cases.push_back({{"job_id", c.job_id},
                     {"attempt", c.attempt},
                     {"case_key", c.case_key},
                     {"time_limit_s", double_to_json(c.time_limit_s)},
                     {"scene", c.scene}});
  }
  return {{"format_version", kManifestFormatVersion},
          {"batch_id", m.batch_id},
          {"task_index", m.task_index},
          {"result_dir", m.result_dir},
          {"cases", std::move(cases)}};
}

TaskManifest manifest_from_json(const nlohmann::json& value) {
  const JsonReader root(value, "");
  root.expect_object({"format_version", "batch_id", "task_index", "result_dir", "cases"});
  const JsonReader version = root.at("format_version");
  if (version.as_int() != kManifestFormatVersion) {
    version.fail("unsupported manifest format " + std::to_string(version.as_int()) + " (this build reads " +
                 std::to_string(kManifestFormatVersion) + ")");
  }
  TaskManifest m;
  m.batch_id = root.at("batch_id").as_string();
  if (m.batch_id.empty()) root.at("batch_id").fail("is empty");
  const JsonReader index = root.at("task_index");
  m.task_index = index.as_int();
  if (m.task_index < 0) index.fail("must be >= 0");
  const JsonReader dir = root.at("result_dir");
  m.result_dir = dir.as_string();
  if (!std::filesystem::path(m.result_dir).is_absolute()) dir.fail("must be an absolute path");

  const JsonReader cases = root.at("cases");
  if (cases.size() == 0) cases.fail("a task needs at least one case");
  std::set<std::pair<std::string, int>> seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const JsonReader c = cases.at(i);
    c.expect_object({"job_id", "attempt", "case_key", "time_limit_s", "scene"});
    ManifestCase mc;
    mc.job_id = c.at("job_id").as_int64();
    mc.attempt = c.at("attempt").as_int();
    mc.case_key = c.at("case_key").as_string();
    try {
      validate_case_identity(mc.case_key, mc.attempt);
    } catch (const std::invalid_argument& e) {
      c.fail(e.what());
    }
    if (!seen.insert({mc.case_key, mc.attempt}).second) c.at("case_key").fail("duplicate (case_key, attempt)");
    const JsonReader limit = c.at("time_limit_s");
    mc.time_limit_s = limit.as_double();
    if (!std::isfinite(mc.time_limit_s) || mc.time_limit_s <= 0) limit.fail("must be > 0");
    const JsonReader scene = c.at("scene");
    if (!scene.raw().is_object()) scene.fail("expected an object");
    mc.scene = scene.raw();
    m.cases.push_back(std::move(mc));
  }
  return m;
}

std::string manifest_file_name(int task_index) {
  if (task_index < 0) throw std::invalid_argument("task_index must be >= 0");
  return "task_" + std::to_string(task_index) + ".json";
}

void write_manifest(const std::filesystem::path& path, const TaskManifest& manifest) {
  const nlohmann::json doc = manifest_to_json(manifest);
  manifest_from_json(doc);
  write_file_atomic(path, doc.dump() + "\n");
}

TaskManifest read_manifest(const std::filesystem::path& path) {
  const auto text = read_file_if_exists(path);
  if (!text) throw std::runtime_error("manifest '" + path.string() + "' does not exist");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError("", "manifest '" + path.string() + "' is not valid JSON: " + e.what());
  }
  return manifest_from_json(doc);
}

}  // namespace sievebench::jobs::slurm
