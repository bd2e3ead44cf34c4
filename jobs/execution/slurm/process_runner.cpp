#include "jobs/execution/slurm/process_runner.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <sstream>

extern char** environ;

namespace sievebench::jobs::slurm {
namespace {

struct Pipe {
  int fd[2] = {-1, -1};
  Pipe() {
    if (pipe2(fd, O_CLOEXEC) != 0) throw ProcessError(std::string("pipe2: ") + std::strerror(errno));
  }
  ~Pipe() { close_both(); }
  void close_end(int i) {
    if (fd[i] >= 0) ::close(fd[i]);
    fd[i] = -1;
  }
  void close_both() { close_end(0); close_end(1); }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
};

// Environment for the child, built before fork (no allocation between fork and exec).
std::vector<std::string> child_environment(const ProcessOptions& options) {
  std::vector<std::string> out;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    std::string entry(*e);
    const std::string name = entry.substr(0, entry.find('='));
    bool replaced = false;
    for (const auto& [key, value] : options.env) replaced = replaced || key == name;
    if (!replaced) out.push_back(std::move(entry));
  }
  for (const auto& [key, value] : options.env) out.push_back(key + "=" + value);
  return out;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options) {
  if (argv.empty() || argv[0].empty()) throw ProcessError("run_process: empty argv");
  std::vector<std::string> args = argv;
  std::vector<char*> c_args = c_strings(args);
  std::vector<std::string> env = child_environment(options);
  std::vector<char*> c_env = c_strings(env);

  Pipe out, err, exec_status;
  const pid_t pid = fork();
  if (pid < 0) throw ProcessError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    setpgid(0, 0);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, 0);
    dup2(out.fd[1], 1);
    dup2(err.fd[1], 2);
    execvpe(c_args[0], c_args.data(), c_env.data());
    const int code = errno;
    [[maybe_unused]] const ssize_t n = ::write(exec_status.fd[1], &code, sizeof code);
    _exit(127);
  }
  out.close_end(1);
  err.close_end(1);
  exec_status.close_end(1);

  int exec_errno = 0;
  ssize_t got = -1;
  do {
    got = ::read(exec_status.fd[0], &exec_errno, sizeof exec_errno);
  } while (got < 0 && errno == EINTR);
  if (got == static_cast<ssize_t>(sizeof exec_errno)) {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    throw ProcessError("cannot execute '" + argv[0] + "': " + std::strerror(exec_errno));
  }

  ProcessResult result;
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options.timeout_s));
  std::string* sinks[2] = {&result.stdout_text, &result.stderr_text};
  int fds[2] = {out.fd[0], err.fd[0]};
  char buffer[65536];
  while (fds[0] >= 0 || fds[1] >= 0) {
    int wait_ms = -1;
    if (options.timeout_s > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) {
        result.timed_out = true;
        kill(-pid, SIGKILL);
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
    const int ready = poll(pfd, n, wait_ms);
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
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
  }
  return result;
}

std::string describe_failure(const std::vector<std::string>& argv, const ProcessResult& result) {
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
  const auto end = text.find('\n');
  const std::string first = text.substr(0, end);
  if (!first.empty()) s << ": " << first;
  return s.str();
}

}  // namespace sievebench::jobs::slurm
