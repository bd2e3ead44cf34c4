#include "jobs/execution/slurm/manifest.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <algorithm>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "jobs/io/atomic_file.h"
#include "jobs/io/input_file.h"
#include "jobs/io/json_text.h"
#include "jobs/execution/slurm/case_file_names.h"
#include "jobs/io/json_reader.h"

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
  if (const std::string why = validate_result_dir(m.result_dir); !why.empty()) dir.fail(why);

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

std::string validate_result_dir(const std::string& result_dir) {
  const std::string rule = " (must be a relative path inside the shared directory)";
  if (result_dir.empty()) return "is empty" + rule;
  if (result_dir.find('\0') != std::string::npos) return "contains a NUL byte" + rule;
  if (result_dir.front() == '/') return "is an absolute path" + rule;
  std::size_t begin = 0;
  while (begin <= result_dir.size()) {
    const std::size_t end = std::min(result_dir.find('/', begin), result_dir.size());
    const std::string_view part = std::string_view(result_dir).substr(begin, end - begin);
    if (part.empty() || part == "." || part == "..") {
      return "has " + (part.empty() ? std::string("an empty") : "a '" + std::string(part) + "'") + " component" + rule;
    }
    begin = end + 1;
  }
  return {};
}

std::filesystem::path confined_result_dir(const std::filesystem::path& shared_dir, const std::string& result_dir) {
  namespace fs = std::filesystem;
  if (const std::string why = validate_result_dir(result_dir); !why.empty()) {
    throw std::runtime_error("result_dir '" + result_dir + "' " + why);
  }
  std::error_code ec;
  const fs::path root = fs::canonical(shared_dir, ec);
  if (ec || !fs::is_directory(root)) {
    throw std::runtime_error("shared directory '" + shared_dir.string() + "' is not an existing directory" +
                             (ec ? ": " + ec.message() : std::string()));
  }
  fs::path dir = root;
  for (const fs::path& part : fs::path(result_dir)) {
    dir /= part;
    struct stat st {};
    if (::lstat(dir.c_str(), &st) != 0) {
      if (errno != ENOENT) throw std::runtime_error("cannot examine '" + dir.string() + "': " + std::strerror(errno));
      if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
        throw std::runtime_error("cannot create '" + dir.string() + "': " + std::strerror(errno));
      }
      if (::lstat(dir.c_str(), &st) != 0) {
        throw std::runtime_error("cannot examine '" + dir.string() + "': " + std::strerror(errno));
      }
    }
    if (S_ISLNK(st.st_mode)) {
      throw std::runtime_error("result directory component '" + dir.string() +
                               "' is a symbolic link (result paths must stay inside the shared directory " +
                               root.string() + ")");
    }
    if (!S_ISDIR(st.st_mode)) throw std::runtime_error("result directory component '" + dir.string() + "' is not a directory");
  }
  return dir;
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
  const auto text = read_input_file_if_exists(path, "manifest", kMaxSharedFileBytes);
  if (!text) throw std::runtime_error("manifest '" + path.string() + "' does not exist");
  nlohmann::json doc;
  try {
    doc = parse_json_file_text(*text, "manifest '" + path.string() + "'");
  } catch (const std::runtime_error& e) {
    throw FormatError("", e.what());
  }
  return manifest_from_json(doc);
}

}  // namespace sievebench::jobs::slurm
