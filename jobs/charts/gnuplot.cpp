#include "jobs/charts/gnuplot.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace sievebench::jobs {
namespace {

bool executable_file(const std::string& path) {
  struct stat st {};
  return !path.empty() && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

}  // namespace

GnuplotLocation find_gnuplot() {
  GnuplotLocation loc;
  if (const char* forced = std::getenv(kGnuplotEnv)) {
    loc.looked_at = std::string(kGnuplotEnv) + "=" + forced;
    if (executable_file(forced)) loc.path = forced;
    return loc;
  }
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env ? path_env : "";
  loc.looked_at = "PATH=" + path;
  std::size_t begin = 0;
  while (begin <= path.size()) {
    const std::size_t end = std::min(path.find(':', begin), path.size());
    const std::string dir = path.substr(begin, end - begin);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/gnuplot";
    if (executable_file(candidate)) {
      loc.path = candidate;
      return loc;
    }
    begin = end + 1;
  }
  return loc;
}

ProcessOutcome run_process(const std::vector<std::string>& argv_in, const std::string& work_dir, double timeout_s) {
  if (argv_in.empty()) throw std::invalid_argument("run_process: empty argv");
  std::vector<std::string> args = argv_in;
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull < 0 || ::dup2(devnull, 0) < 0 || ::dup2(fds[1], 1) < 0 || ::dup2(fds[1], 2) < 0) _exit(126);
    if (::chdir(work_dir.c_str()) != 0) _exit(126);
    ::execv(argv[0], argv.data());
    _exit(127);
  }
  ::close(fds[1]);
  ProcessOutcome out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      out.timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child closed its output (normally: exited)
    out.output.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) out.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) out.signal = WTERMSIG(status);
  return out;
}

PngTerminal probe_png_terminal(const std::string& gnuplot) {
  const ProcessOutcome r = run_process({gnuplot, "-e", "set terminal pngcairo"}, ".", 20.0);
  return r.exit_code == 0 ? PngTerminal::pngcairo : PngTerminal::png;
}

bool probe_pdf_terminal(const std::string& gnuplot) {
  return run_process({gnuplot, "-e", "set terminal pdfcairo"}, ".", 20.0).exit_code == 0;
}

}  // namespace sievebench::jobs
