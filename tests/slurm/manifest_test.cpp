#include "jobs/slurm/manifest.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "jobs/slurm/format_error.h"

namespace sievebench::jobs::slurm {
namespace {

TaskManifest sample() {
  TaskManifest m;
  m.batch_id = "sb-7f3a-0";
  m.task_index = 3;
  m.result_dir = "/shared/results/sweep1";
  m.cases.push_back({17, 1, std::string(64, 'a'), 600.0, {{"run", {{"time_step_s", 1e-6}}}}});
  m.cases.push_back({18, 2, std::string(64, 'b'), 0.1 / 3.0, {{"run", {{"seed", 4}}}}});
  return m;
}

std::string error_pointer(const nlohmann::json& doc) {
  try {
    manifest_from_json(doc);
  } catch (const FormatError& e) {
    return e.pointer();
  }
  return "(no error)";
}

TEST(SlurmManifest, FileRoundTrip) {
  const auto dir = std::filesystem::temp_directory_path() / ("sb_manifest_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / manifest_file_name(3);
  EXPECT_EQ(path.filename(), "task_3.json");
  write_manifest(path, sample());
  const TaskManifest back = read_manifest(path);
  EXPECT_EQ(back.batch_id, "sb-7f3a-0");
  EXPECT_EQ(back.task_index, 3);
  EXPECT_EQ(back.result_dir, "/shared/results/sweep1");
  ASSERT_EQ(back.cases.size(), 2u);
  EXPECT_EQ(back.cases[1].job_id, 18);
  EXPECT_EQ(back.cases[1].attempt, 2);
  EXPECT_EQ(back.cases[1].case_key, std::string(64, 'b'));
  EXPECT_EQ(back.cases[1].time_limit_s, 0.1 / 3.0);  // exact: shortest round-trip double text
  EXPECT_EQ(back.cases[0].scene, sample().cases[0].scene);
  EXPECT_FALSE(std::filesystem::exists(dir / "task_3.json.tmp"));
  std::filesystem::remove_all(dir);
}

TEST(SlurmManifest, InvalidManifestsNameTheField) {
  const nlohmann::json good = manifest_to_json(sample());
  EXPECT_EQ(error_pointer(good), "(no error)");
  nlohmann::json doc = good;
  doc["format_version"] = 2;
  EXPECT_EQ(error_pointer(doc), "/format_version");
  doc = good;
  doc["result_dir"] = "relative/dir";
  EXPECT_EQ(error_pointer(doc), "/result_dir");
  doc = good;
  doc["cases"] = nlohmann::json::array();
  EXPECT_EQ(error_pointer(doc), "/cases");
  doc = good;
  doc["cases"][1]["case_key"] = "../x";
  EXPECT_EQ(error_pointer(doc), "/cases/1");
  doc = good;
  doc["cases"][1]["case_key"] = doc["cases"][0]["case_key"];
  doc["cases"][1]["attempt"] = 1;
  EXPECT_EQ(error_pointer(doc), "/cases/1/case_key");
  doc = good;
  doc["cases"][0]["time_limit_s"] = 0;
  EXPECT_EQ(error_pointer(doc), "/cases/0/time_limit_s");
  doc = good;
  doc["cases"][0]["scene"] = "G1";
  EXPECT_EQ(error_pointer(doc), "/cases/0/scene");
  doc = good;
  doc["cases"][0]["colour"] = "red";
  EXPECT_EQ(error_pointer(doc), "/cases/0/colour");
  doc = good;
  doc.erase("batch_id");
  EXPECT_EQ(error_pointer(doc), "/batch_id");
}

TEST(SlurmManifest, WriteRefusesAnInvalidManifestAndChangesNothing) {
  const auto dir = std::filesystem::temp_directory_path() / ("sb_manifest_bad_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  TaskManifest m = sample();
  m.cases.clear();
  EXPECT_THROW(write_manifest(dir / "task_0.json", m), FormatError);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::ofstream(dir / "broken.json") << "{\"format_version\": 1,";
  EXPECT_THROW(read_manifest(dir / "broken.json"), FormatError);
  EXPECT_THROW(read_manifest(dir / "absent.json"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
