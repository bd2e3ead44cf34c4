#include "jobs/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <iostream>
#include <random>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <system_error>

#include "jobs/io/input_file.h"

namespace sievebench::jobs {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void throw_errno(int code, const std::string& what, const fs::path& path) {
  throw std::system_error(code, std::generic_category(), what + " '" + path.string() + "'");
}

// Unbuffered-by-the-OS stream onto a file descriptor; the first failing write(2) is kept in `error`
// and sets badbit.
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd) { setp(buf_.data(), buf_.data() + buf_.size()); }
  int error = 0;

 protected:
  int_type overflow(int_type ch) override {
    if (!flush_buffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return flush_buffer() ? 0 : -1; }

 private:
  bool flush_buffer() {
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0) {
        if (errno == EINTR) continue;
        error = errno;
        return false;
      }
      p += n;
    }
    setp(buf_.data(), buf_.data() + buf_.size());
    return true;
  }

  int fd_;
  std::array<char, 65536> buf_{};
};

// Runs `fill` on a stream onto fd; throws (naming `path`) when a write failed.
void fill_fd(int fd, const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  FdBuf buf(fd);
  std::ostream out(&buf);
  fill(out);
  out.flush();
  if (buf.error != 0) throw_errno(buf.error, "cannot write", path);
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
}

enum class Target { replace, fifo };

// What `path` is now (links not followed): replace (new path, regular file, symlink) or fifo;
// throws for the kinds never written. `mode` gets a regular file's permission bits, 0 otherwise.
Target classify(const fs::path& path, SpecialTargets special, mode_t& mode) {
  struct stat st {};
  mode = 0;
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return Target::replace;
    throw_errno(errno, "cannot examine output path", path);
  }
  if (S_ISREG(st.st_mode)) {
    mode = st.st_mode & 07777;
    return Target::replace;
  }
  if (S_ISLNK(st.st_mode)) return Target::replace;
  if (S_ISFIFO(st.st_mode) && special == SpecialTargets::stream) return Target::fifo;
  throw std::runtime_error("refusing to write '" + path.string() + "': it is " + file_type_text(st.st_mode) +
                           (special == SpecialTargets::stream ? ", not a regular file, a FIFO or -"
                                                              : ", not a regular file"));
}

void fsync_directory(const fs::path& dir) {
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

// Renames `from` over `to` (links at `to` replaced, not followed), fsyncs the directory; removes
// `from` on failure.
void rename_into_place(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) {
    const int code = errno;
    ::unlink(from.c_str());
    throw_errno(code, "cannot rename the temporary file to", to);
  }
  fsync_directory(to.parent_path());
}

// A new file `.<name>.<random>.tmp` beside `path`, created exclusively (never through a link),
// with permission bits `mode` (0: 0644 & ~umask).
int create_temporary(const fs::path& path, mode_t mode, fs::path& tmp) {
  std::random_device rd;
  std::uniform_int_distribution<unsigned> digit(0, 35);
  static constexpr char kAlphabet[] = "0123456789abcdefghijklmnopqrstuvwxyz";
  for (int tries = 0; tries < 100; ++tries) {
    std::string name(1, '.');
    name += path.filename().string();
    name += '.';
    for (int i = 0; i < 10; ++i) name += kAlphabet[digit(rd)];
    tmp = path.parent_path() / (name + ".tmp");
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode ? mode : 0644);
    if (fd >= 0) {
      if (mode != 0) ::fchmod(fd, mode);  // the creation mode is masked by the umask
      return fd;
    }
    if (errno != EEXIST) throw_errno(errno, "cannot create a temporary file beside", path);
  }
  throw_errno(EEXIST, "cannot create a temporary file beside", path);
}

void write_fifo(const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) throw_errno(errno, "cannot open", path);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISFIFO(st.st_mode)) {  // replaced since it was examined
    ::close(fd);
    throw std::runtime_error("refusing to write '" + path.string() + "': it is no longer a FIFO");
  }
  try {
    fill_fd(fd, path, fill);
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) throw_errno(errno, "cannot close", path);
}

}  // namespace

void write_file_atomic(const fs::path& path, const std::function<void(std::ostream&)>& fill, SpecialTargets special) {
  if (path.empty()) throw std::runtime_error("empty output path");
  if (path == "-") {
    if (special != SpecialTargets::stream) throw std::runtime_error("refusing to write '-': not a file name here");
    fill(std::cout);
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("cannot write to standard output");
    return;
  }
  mode_t mode = 0;
  if (classify(path, special, mode) == Target::fifo) return write_fifo(path, fill);
  fs::path tmp;
  const int fd = create_temporary(path, mode, tmp);
  try {
    fill_fd(fd, tmp, fill);
    if (::fsync(fd) != 0) throw_errno(errno, "cannot fsync", tmp);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const int code = errno;
    ::unlink(tmp.c_str());
    throw_errno(code, "cannot close", tmp);
  }
  // Examined again just before the rename: a directory put there meanwhile is never replaced.
  try {
    mode_t unused = 0;
    classify(path, SpecialTargets::refuse, unused);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  rename_into_place(tmp, path);
}

void write_file_atomic(const fs::path& path, std::string_view content, SpecialTargets special) {
  write_file_atomic(
      path, [content](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); },
      special);
}

void install_file_atomic(const fs::path& staged, const fs::path& path) {
  mode_t mode = 0;
  try {
    classify(path, SpecialTargets::refuse, mode);
  } catch (...) {
    ::unlink(staged.c_str());
    throw;
  }
  rename_into_place(staged, path);
}

}  // namespace sievebench::jobs
