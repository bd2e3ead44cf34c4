#include "jobs/slurm/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <system_error>

namespace sievebench::jobs::slurm {
namespace {

std::filesystem::path temp_dir(const char* tag) {
  auto dir = std::filesystem::temp_directory_path() / (std::string("sb_slurm_") + tag + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(SlurmAtomicFile, WritesReplacesAndLeavesNoTemporary) {
  const auto dir = temp_dir("atomic");
  write_file_atomic(dir / "a.json", "first");
  write_file_atomic(dir / "a.json", "second", dir / "a.json.part");
  EXPECT_EQ(read_file_if_exists(dir / "a.json"), "second");
  EXPECT_FALSE(std::filesystem::exists(dir / "a.json.tmp"));
  EXPECT_FALSE(std::filesystem::exists(dir / "a.json.part"));
  EXPECT_FALSE(read_file_if_exists(dir / "missing").has_value());
  std::filesystem::remove_all(dir);
}

TEST(SlurmAtomicFile, MissingDirectoryThrowsNamingThePath) {
  const auto dir = temp_dir("atomic_missing");
  try {
    write_file_atomic(dir / "nope" / "a.json", "x");
    FAIL() << "no exception";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sievebench::jobs::slurm
