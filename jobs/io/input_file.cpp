#include "jobs/io/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace sievebench::jobs {
namespace {

std::string named(std::string_view kind, const std::filesystem::path& path) {
  return std::string(kind) + " '" + path.string() + "'";
}

std::string limit_text(std::size_t max_bytes) {
  return max_bytes % kMiB == 0 ? std::to_string(max_bytes / kMiB) + " MiB" : std::to_string(max_bytes) + " bytes";
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

const char* file_type_text(unsigned st_mode) {
  const auto mode = static_cast<mode_t>(st_mode);
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::optional<std::string> read_input_file_if_exists(const std::filesystem::path& path, std::string_view kind,
                                                     std::size_t max_bytes) {
  if (path.empty()) throw InputFileError("empty path for the " + std::string(kind));
  const Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC));
  if (fd.get() < 0) {
    if (errno == ENOENT) return std::nullopt;
    throw InputFileError("cannot open " + named(kind, path) + ": " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) {
    throw InputFileError("cannot examine " + named(kind, path) + ": " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    throw InputFileError(named(kind, path) + " is " + file_type_text(st.st_mode) + ", not a regular file");
  }
  const auto too_large = [&](const std::string& detail) {
    return InputFileError(named(kind, path) + " is larger than the limit of " + limit_text(max_bytes) + " for a " +
                          std::string(kind) + " (" + detail + ")");
  };
  if (st.st_size < 0 || static_cast<std::size_t>(st.st_size) > max_bytes) {
    throw too_large(std::to_string(st.st_size) + " bytes");
  }
  // Blocking reads from here on (a regular file never blocks long; O_NONBLOCK is kept harmlessly).
  std::string out;
  out.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[65536];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw InputFileError("cannot read " + named(kind, path) + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    if (out.size() + static_cast<std::size_t>(n) > max_bytes) throw too_large("it grew while being read");
    out.append(buffer, static_cast<std::size_t>(n));
  }
  return out;
}

std::string read_input_file(const std::filesystem::path& path, std::string_view kind, std::size_t max_bytes) {
  std::optional<std::string> text = read_input_file_if_exists(path, kind, max_bytes);
  if (!text) throw InputFileError("cannot open " + named(kind, path) + ": " + std::strerror(ENOENT));
  return std::move(*text);
}

}  // namespace sievebench::jobs
