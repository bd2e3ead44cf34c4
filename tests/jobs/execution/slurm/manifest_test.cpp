#include "jobs/execution/slurm/manifest.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "jobs/execution/slurm/format_error.h"

namespace sievebench::jobs::slurm {
namespace {

TaskManifest sample() {
  TaskManifest m;
  m.batch_id = "sb-7f3a-0";
  m.task_index = 3;
  m.result_dir = "sb-7f3a-0/results";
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
  EXPECT_EQ(back.result_dir, "sb-7f3a-0/results");
  ASSERT_EQ(back.cases.size(), 2u);
  EXPECT_EQ(back.cases[1].job_id, 18);
  EXPECT_EQ(back.cases[1].attempt, 2);
  EXPECT_EQ(back.cases[1].case_key, std::string(64, 'b'));
  EXPECT_EQ(back.cases[1].time_limit_s, 0.1 / 3.0);  // exact: shortest round-trip double text
  EXPECT_EQ(back.cases[0].scene, sample().cases[0].scene);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);  // no temporary left
  std::filesystem::remove_all(dir);
}

TEST(SlurmManifest, InvalidManifestsNameTheField) {
  const nlohmann::json good = manifest_to_json(sample());
  EXPECT_EQ(error_pointer(good), "(no error)");
  nlohmann::json doc = good;
  doc["format_version"] = 1;
  EXPECT_EQ(error_pointer(doc), "/format_version");
  // result_dir: relative to the shared directory, plain names only.
  for (const char* bad : {"/etc/sb", "", "../outside", "b/../../x", "b//r", "./r", "b/."}) {
    doc = good;
    doc["result_dir"] = bad;
    EXPECT_EQ(error_pointer(doc), "/result_dir") << bad;
  }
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
  std::ofstream(dir / "broken.json") << "{\"format_version\": 1, \"s3cr3t\"";
  try {
    read_manifest(dir / "broken.json");
    ADD_FAILURE() << "no error";
  } catch (const FormatError& e) {  // where, not what was read
    EXPECT_NE(std::string(e.what()).find("JSON syntax error at line 1, column"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("s3cr3t"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_manifest(dir / "absent.json"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

// Result directories stay inside the shared directory: a link planted as a component (pointing
// outside) is refused and nothing is created outside.
TEST(SlurmManifest, ConfinedResultDirIsCreatedInsideAndRefusesLinks) {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / ("sb_manifest_confined_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "shared");
  fs::create_directories(dir / "outside");
  const fs::path made = confined_result_dir(dir / "shared", "b1/results");
  EXPECT_EQ(made, fs::canonical(dir / "shared" / "b1" / "results"));
  fs::create_directory_symlink(dir / "outside", dir / "shared" / "b2");
  EXPECT_THROW(confined_result_dir(dir / "shared", "b2/results"), std::runtime_error);
  std::ofstream(dir / "shared" / "file") << "x";
  EXPECT_THROW(confined_result_dir(dir / "shared", "file/results"), std::runtime_error);
  EXPECT_THROW(confined_result_dir(dir / "shared", "../outside/x"), std::runtime_error);
  EXPECT_THROW(confined_result_dir(dir / "missing", "b1"), std::runtime_error);
  EXPECT_TRUE(fs::is_empty(dir / "outside"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
