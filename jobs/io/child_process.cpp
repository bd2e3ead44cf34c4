#include "jobs/io/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#if __has_include(<linux/close_range.h>)
#include <linux/close_range.h>
#endif

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <optional>
#include <sstream>
#include <thread>

extern char** environ;

namespace sievebench::jobs {
namespace {

using SteadyClock = std::chrono::steady_clock;

struct Pipe {
  int fd[2] = {-1, -1};
  Pipe() {
    if (::pipe2(fd, O_CLOEXEC) != 0) throw ChildProcessError(ChildProcessError::Stage::setup, std::string("pipe2: ") + std::strerror(errno));
  }
  ~Pipe() {
    close_end(0);
    close_end(1);
  }
  void close_end(int i) {
    if (fd[i] >= 0) ::close(fd[i]);
    fd[i] = -1;
  }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
};

// What the child reports through the status pipe when it cannot exec.
struct StartFailure {
  int stage = 0;  // 0: exec, 1: chdir to work_dir
  int error = 0;  // errno
};

// argv and environment as C arrays, built before fork (no allocation between fork and exec).
struct Prepared {
  std::vector<std::string> args, env;
  std::vector<char*> c_args, c_env;
  int max_fd = 1024;  // fallback bound for the close-on-exec loop
};

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

Prepared prepare(const std::vector<std::string>& argv, const ChildOptions& options) {
  if (argv.empty() || argv[0].empty()) throw ChildProcessError(ChildProcessError::Stage::setup, "cannot start a child process: empty argv");
  Prepared p;
  p.args = argv;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    const bool replaced = std::any_of(options.env.begin(), options.env.end(),
                                      [&name](const auto& kv) { return kv.first == name; });
    if (!replaced) p.env.push_back(std::move(entry));
  }
  for (const auto& [key, value] : options.env) p.env.push_back(key + "=" + value);
  p.c_args = c_strings(p.args);
  p.c_env = c_strings(p.env);
  const long open_max = ::sysconf(_SC_OPEN_MAX);
  p.max_fd = open_max > 0 ? static_cast<int>(std::min<long>(open_max, 1 << 16)) : 1024;
  return p;
}

// In the child, async-signal-safe calls only: every descriptor >= 3 becomes close-on-exec.
void cloexec_from_3(int max_fd) {
#ifdef CLOSE_RANGE_CLOEXEC
  if (::close_range(3, ~0U, CLOSE_RANGE_CLOEXEC) == 0) return;
#endif
  for (int fd = 3; fd < max_fd; ++fd) {
    const int flags = ::fcntl(fd, F_GETFD);
    if (flags >= 0 && (flags & FD_CLOEXEC) == 0) ::fcntl(fd, F_SETFD, flags | FD_CLOEXEC);
  }
}

[[noreturn]] void child_fail(int status_fd, int stage) {
  const StartFailure f{stage, errno};
  [[maybe_unused]] const ssize_t n = ::write(status_fd, &f, sizeof f);
  _exit(127);
}

// Forks and execs; out_fd/err_fd (-1: inherited) become the child's stdout/stderr. Returns once the
// exec has succeeded (the status pipe closed on exec), throws ChildProcessError otherwise.
pid_t start(const std::vector<std::string>& argv, const ChildOptions& options, Prepared& p, int out_fd, int err_fd) {
  Pipe status;
  const pid_t pid = ::fork();
  if (pid < 0) throw ChildProcessError(ChildProcessError::Stage::setup, std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    if (options.own_process_group) ::setpgid(0, 0);
    const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (devnull < 0 || ::dup2(devnull, 0) < 0) child_fail(status.fd[1], 0);
    if (out_fd >= 0 && ::dup2(out_fd, 1) < 0) child_fail(status.fd[1], 0);
    if (err_fd >= 0 && ::dup2(err_fd, 2) < 0) child_fail(status.fd[1], 0);
    if (!options.work_dir.empty() && ::chdir(options.work_dir.c_str()) != 0) child_fail(status.fd[1], 1);
    cloexec_from_3(p.max_fd);
    if (options.search_path) {
      ::execvpe(p.c_args[0], p.c_args.data(), p.c_env.data());
    } else {
      ::execve(p.c_args[0], p.c_args.data(), p.c_env.data());
    }
    child_fail(status.fd[1], 0);
  }
  status.close_end(1);
  StartFailure f;
  ssize_t got = -1;
  do {
    got = ::read(status.fd[0], &f, sizeof f);
  } while (got < 0 && errno == EINTR);
  if (got == static_cast<ssize_t>(sizeof f)) {
    int st = 0;
    while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    if (f.stage == 1) {
      throw ChildProcessError(ChildProcessError::Stage::work_dir, "cannot start '" + argv[0] + "' in '" + options.work_dir + "': " + std::strerror(f.error));
    }
    throw ChildProcessError(ChildProcessError::Stage::exec, "cannot execute '" + argv[0] + "': " + std::strerror(f.error));
  }
  return pid;
}

void kill_child(pid_t pid, const ChildOptions& options) { ::kill(options.own_process_group ? -pid : pid, SIGKILL); }

// Reaps the child; with a deadline, kills it once the deadline has passed.
int reap(pid_t pid, const std::optional<SteadyClock::time_point>& deadline, const ChildOptions& options,
         ChildResult& result) {
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, deadline ? WNOHANG : 0);
    if (r == pid) return status;
    if (r < 0 && errno != EINTR) return status;
    if (r == 0 && deadline && SteadyClock::now() >= *deadline) {
      result.timed_out = true;
      kill_child(pid, options);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      return status;
    }
    if (r == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

ChildEnd decode_wait_status(int wait_status) {
  ChildEnd end;
  if (WIFEXITED(wait_status)) {
    end.exit_code = WEXITSTATUS(wait_status);
  } else if (WIFSIGNALED(wait_status)) {
    end.signal = WTERMSIG(wait_status);
  }
  return end;
}

pid_t spawn_child(const std::vector<std::string>& argv, const ChildOptions& options) {
  if (options.output != ChildOptions::Output::inherited) {
    throw ChildProcessError(ChildProcessError::Stage::setup, "spawn_child: output must be inherited (nothing would read a pipe)");
  }
  Prepared p = prepare(argv, options);
  return start(argv, options, p, -1, -1);
}

ChildResult run_child(const std::vector<std::string>& argv, const ChildOptions& options) {
  Prepared p = prepare(argv, options);
  const bool capture = options.output != ChildOptions::Output::inherited;
  const bool merged = options.output == ChildOptions::Output::merged;
  std::optional<Pipe> out, err;
  if (capture) out.emplace();
  if (capture && !merged) err.emplace();
  const int out_w = out ? out->fd[1] : -1;
  const pid_t pid = start(argv, options, p, out_w, err ? err->fd[1] : out_w);
  if (out) out->close_end(1);
  if (err) err->close_end(1);

  ChildResult result;
  std::optional<SteadyClock::time_point> deadline;
  if (options.timeout_s > 0) {
    deadline = SteadyClock::now() +
               std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(options.timeout_s));
  }
  std::string* sinks[2] = {&result.stdout_text, &result.stderr_text};
  int fds[2] = {out ? out->fd[0] : -1, err ? err->fd[0] : -1};
  char buffer[65536];
  while (fds[0] >= 0 || fds[1] >= 0) {
    int wait_ms = -1;
    if (deadline) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(*deadline - SteadyClock::now());
      if (left.count() <= 0) {
        result.timed_out = true;
        kill_child(pid, options);
        break;
      }
      wait_ms = static_cast<int>(std::min<long long>(left.count(), 1000));
    }
    pollfd pfd[2];
    nfds_t n = 0;
    int which[2];
    for (int i = 0; i < 2; ++i) {
      if (fds[i] < 0) continue;
      pfd[n] = {fds[i], POLLIN, 0};
      which[n++] = i;
    }
    const int ready = ::poll(pfd, n, wait_ms);
    if (ready < 0 && errno != EINTR) break;
    for (nfds_t k = 0; k < n && ready > 0; ++k) {
      if ((pfd[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t r = ::read(pfd[k].fd, buffer, sizeof buffer);
      if (r > 0) {
        sinks[which[k]]->append(buffer, static_cast<std::size_t>(r));
      } else if (r == 0 || (errno != EINTR && errno != EAGAIN)) {
        fds[which[k]] = -1;
      }
    }
  }
  // The pipes are closed (or the child was killed): a child that closed its output but keeps
  // running is still held to the deadline.
  const ChildEnd end = decode_wait_status(reap(pid, result.timed_out ? std::nullopt : deadline, options, result));
  result.exit_code = end.exit_code;
  result.signal = end.signal;
  return result;
}

std::string describe_failure(const std::vector<std::string>& argv, const ChildResult& result) {
  std::ostringstream s;
  s << (argv.empty() ? std::string("(empty)") : argv[0]);
  if (result.timed_out) {
    s << " timed out";
  } else if (result.signal != 0) {
    s << " killed by signal " << result.signal;
  } else {
    s << " exited with " << result.exit_code;
  }
  const std::string& text = result.stderr_text.empty() ? result.stdout_text : result.stderr_text;
  const std::string first = text.substr(0, text.find('\n'));
  if (!first.empty()) s << ": " << first;
  return s.str();
}

}  // namespace sievebench::jobs
