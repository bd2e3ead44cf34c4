// The one writer of output files (jobs/io/atomic_file.h) and the one reader of input files
// (jobs/io/input_file.h): planted links are never followed, directories and FIFOs are never mistaken
// for files, nothing is left behind on failure. Targets are only files, links, FIFOs and
// directories made by the test in its own temporary directory (never a device: we may be root).
#include "jobs/io/atomic_file.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "jobs/io/input_file.h"

namespace sievebench::jobs {
namespace {

namespace fs = std::filesystem;

class FileSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "sb_file_safety_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string slurp(const fs::path& p) const {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::set<std::string> names() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.insert(e.path().filename().string());
    return out;
  }
  static std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

TEST_F(FileSafety, WritesAndReplacesAtomicallyLeavingNoTemporary) {
  write_file_atomic(dir_ / "a.json", "first");
  write_file_atomic(dir_ / "a.json", std::string_view("second"));
  EXPECT_EQ(slurp(dir_ / "a.json"), "second");
  write_file_atomic(dir_ / "b.csv", [](std::ostream& out) {
    for (int i = 0; i < 100000; ++i) out << i << '\n';  // several buffers
  });
  EXPECT_EQ(fs::file_size(dir_ / "b.csv"), 588890u);  // 10*2 + 90*3 + 900*4 + 9000*5 + 90000*6 bytes
  EXPECT_EQ(names(), (std::set<std::string>{"a.json", "b.csv"}));
}

TEST_F(FileSafety, ReplacedFileKeepsItsPermissionBits) {
  write_file_atomic(dir_ / "p", "x");
  ASSERT_EQ(::chmod((dir_ / "p").c_str(), 0640), 0);
  write_file_atomic(dir_ / "p", "y");
  struct stat st {};
  ASSERT_EQ(::stat((dir_ / "p").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
}

// A link planted at the target, or at the fixed temporary name the old writer used (F.tmp), never
// makes a write land in the victim.
TEST_F(FileSafety, PlantedLinksAreReplacedNeverFollowed) {
  std::ofstream(dir_ / "victim") << "precious";
  fs::create_symlink(dir_ / "victim", dir_ / "out.csv");
  fs::create_symlink(dir_ / "victim", dir_ / "out.csv.tmp");
  fs::create_symlink(dir_ / "missing_victim", dir_ / "dangling");
  write_file_atomic(dir_ / "out.csv", "new content");
  write_file_atomic(dir_ / "dangling", "other");
  EXPECT_EQ(slurp(dir_ / "victim"), "precious");
  EXPECT_FALSE(fs::exists(dir_ / "missing_victim"));
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir_ / "out.csv")));
  EXPECT_EQ(slurp(dir_ / "out.csv"), "new content");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "out.csv.tmp")));  // untouched
  EXPECT_EQ(names(), (std::set<std::string>{"victim", "out.csv", "out.csv.tmp", "dangling"}));
}

TEST_F(FileSafety, DirectoryTargetIsRefusedAndNothingIsLeft) {
  fs::create_directory(dir_ / "d");
  const std::string e = error_of([&] { write_file_atomic(dir_ / "d", std::string(6 << 20, 'x')); });
  EXPECT_NE(e.find("refusing to write '" + (dir_ / "d").string() + "': it is a directory"), std::string::npos) << e;
  EXPECT_TRUE(fs::is_empty(dir_ / "d"));
  EXPECT_EQ(names(), (std::set<std::string>{"d"}));
}

TEST_F(FileSafety, FailureWhileFillingRemovesTheTemporaryAndKeepsTheOldFile) {
  write_file_atomic(dir_ / "f", "old");
  EXPECT_THROW(write_file_atomic(dir_ / "f",
                                 [](std::ostream& out) {
                                   out << std::string(1 << 20, 'y');
                                   throw std::runtime_error("query failed");
                                 }),
               std::runtime_error);
  EXPECT_EQ(slurp(dir_ / "f"), "old");
  EXPECT_EQ(names(), (std::set<std::string>{"f"}));
  const std::string missing = error_of([&] { write_file_atomic(dir_ / "nope" / "a.json", "x"); });
  EXPECT_NE(missing.find("nope"), std::string::npos) << missing;
}

// A FIFO is written directly (streamed) for user --out paths and refused for the program's own files.
TEST_F(FileSafety, FifoIsStreamedOrRefused) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string e = error_of([&] { write_file_atomic(fifo, "x"); });
  EXPECT_NE(e.find("it is a FIFO, not a regular file"), std::string::npos) << e;
  std::string received;
  std::thread reader([&] {
    std::ifstream in(fifo, std::ios::binary);
    received.assign(std::istreambuf_iterator<char>(in), {});
  });
  write_file_atomic(fifo, "through the pipe\n", SpecialTargets::stream);
  reader.join();
  EXPECT_EQ(received, "through the pipe\n");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));  // still the FIFO, not replaced by a file
  EXPECT_EQ(names(), (std::set<std::string>{"pipe"}));
  EXPECT_THROW(write_file_atomic("-", "x"), std::runtime_error);  // "-" only for user outputs
}

TEST_F(FileSafety, InstallMovesAStagedFileAndRefusesADirectory) {
  std::ofstream(dir_ / "staged") << "img";
  fs::create_symlink(dir_ / "victim", dir_ / "final.png");
  install_file_atomic(dir_ / "staged", dir_ / "final.png");
  EXPECT_EQ(slurp(dir_ / "final.png"), "img");
  EXPECT_FALSE(fs::exists(dir_ / "victim"));
  std::ofstream(dir_ / "staged2") << "img";
  fs::create_directory(dir_ / "d.svg");
  EXPECT_THROW(install_file_atomic(dir_ / "staged2", dir_ / "d.svg"), std::runtime_error);
  EXPECT_EQ(names(), (std::set<std::string>{"final.png", "d.svg"}));  // the staged file is removed
}

// ---- input files --------------------------------------------------------------------------------

TEST_F(FileSafety, InputReadsRegularFilesAndLinksToThem) {
  std::ofstream(dir_ / "in.json") << "{}";
  fs::create_symlink(dir_ / "in.json", dir_ / "link.json");
  EXPECT_EQ(read_input_file(dir_ / "in.json", "scene", kMaxJsonInputBytes), "{}");
  EXPECT_EQ(read_input_file(dir_ / "link.json", "scene", kMaxJsonInputBytes), "{}");
  EXPECT_FALSE(read_input_file_if_exists(dir_ / "absent", "scene", kMaxJsonInputBytes).has_value());
  const std::string e = error_of([&] { read_input_file(dir_ / "absent", "scene", kMaxJsonInputBytes); });
  EXPECT_EQ(e, "cannot open scene '" + (dir_ / "absent").string() + "': No such file or directory");
}

// A FIFO would block open(2) and read(2) forever, a directory reads as garbage or EISDIR: both are
// refused at once with the kind of file in the message. (The test would hang, not fail, if the FIFO
// were opened blocking: no writer ever comes.)
TEST_F(FileSafety, InputRefusesFifosAndDirectoriesWithoutBlocking) {
  const fs::path fifo = dir_ / "pipe.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(error_of([&] { read_input_file(fifo, "packing CSV", kMaxCsvInputBytes); }),
            "packing CSV '" + fifo.string() + "' is a FIFO, not a regular file");
  EXPECT_EQ(error_of([&] { read_input_file(dir_, "base_file scene", kMaxJsonInputBytes); }),
            "base_file scene '" + dir_.string() + "' is a directory, not a regular file");
}

TEST_F(FileSafety, InputRefusesFilesAboveTheLimitWithoutReadingThem) {
  const fs::path big = dir_ / "big.csv";
  {
    const int fd = ::open(big.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::ftruncate(fd, static_cast<off_t>(kMaxCsvInputBytes) + 1), 0);  // sparse: no disk used
    ::close(fd);
  }
  EXPECT_EQ(error_of([&] { read_input_file(big, "packing CSV", kMaxCsvInputBytes); }),
            "packing CSV '" + big.string() + "' is larger than the limit of 64 MiB for a packing CSV (" +
                std::to_string(kMaxCsvInputBytes + 1) + " bytes)");
  std::ofstream(dir_ / "small") << "12345";
  EXPECT_THROW(read_input_file(dir_ / "small", "x", 4), InputFileError);
  EXPECT_EQ(read_input_file(dir_ / "small", "x", 5), "12345");  // the limit itself is allowed
}

}  // namespace
}  // namespace sievebench::jobs
