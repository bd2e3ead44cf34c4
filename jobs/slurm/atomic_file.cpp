#include "jobs/slurm/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

namespace sievebench::jobs::slurm {
namespace {

[[noreturn]] void throw_errno(int code, const std::string& what, const std::filesystem::path& path) {
  throw std::system_error(code, std::generic_category(), what + " '" + path.string() + "'");
}

}  // namespace

void write_file_atomic(const std::filesystem::path& final_path, std::string_view content,
                       const std::filesystem::path& tmp_arg) {
  const std::filesystem::path tmp = tmp_arg.empty() ? std::filesystem::path(final_path.string() + ".tmp") : tmp_arg;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno(errno, "cannot create", tmp);
  auto fail = [&](const char* what) {
    const int code = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw_errno(code, what, tmp);
  };
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("cannot fsync");
  if (::close(fd) != 0) {
    const int code = errno;
    ::unlink(tmp.c_str());
    throw_errno(code, "cannot close", tmp);
  }
  if (::rename(tmp.c_str(), final_path.c_str()) != 0) {
    const int code = errno;
    ::unlink(tmp.c_str());
    throw_errno(code, "cannot rename to", final_path);
  }
  std::filesystem::path dir = final_path.parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::optional<std::string> read_file_if_exists(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return std::nullopt;
    throw_errno(errno, "cannot open", path);
  }
  std::string out;
  char buffer[65536];
  while (true) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int code = errno;
      ::close(fd);
      throw_errno(code, "cannot read", path);
    }
    if (n == 0) break;
    out.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

}  // namespace sievebench::jobs::slurm
