// Process harness of the integration tests: the real binary in a per-test temp directory, run to
// completion (with a timeout) or started in the background, plus read-only DB inspection.
#pragma once

#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/job_queue.h"
#include "db/sqlite.h"
#include "jobs/documents/example_scene.h"

namespace sievebench::testing {

struct ExitStatus {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  bool timed_out = false;
  std::string out, err;
};

class Sandbox {
 public:
  Sandbox() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sievebench_it_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
  }
  ~Sandbox() {
    for (pid_t p : background_) {
      ::kill(p, SIGKILL);
      int st = 0;
      ::waitpid(p, &st, 0);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  Sandbox(const Sandbox&) = delete;
  Sandbox& operator=(const Sandbox&) = delete;

  const std::string& dir() const { return dir_; }
  std::string db() const { return dir_ + "/sievebench.db"; }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  // Starts `sievebench <args>` in dir() with `env` added; stdout/stderr go to <tag>.out/.err.
  pid_t start(const std::vector<std::string>& args, const std::vector<std::pair<std::string, std::string>>& env = {},
              const std::string& tag = "bg") {
    std::vector<std::string> argv_s{SIEVEBENCH_EXE};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    const std::string out = path(tag + ".out"), err = path(tag + ".err");
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      if (::chdir(dir_.c_str()) != 0) _exit(126);
      for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
      if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) _exit(126);
      std::vector<char*> argv;
      for (auto& a : argv_s) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      _exit(127);
    }
    background_.push_back(pid);
    return pid;
  }

  ExitStatus wait(pid_t pid, double timeout_s, const std::string& tag = "bg") {
    ExitStatus r;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int st = 0;
    for (;;) {
      const pid_t w = ::waitpid(pid, &st, WNOHANG);
      if (w == pid) break;
      if (std::chrono::steady_clock::now() > end) {
        r.timed_out = true;
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &st, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::erase(background_, pid);
    if (WIFEXITED(st)) r.exit_code = WEXITSTATUS(st);
    if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
    r.out = read(tag + ".out");
    r.err = read(tag + ".err");
    return r;
  }

  ExitStatus run(const std::vector<std::string>& args, const std::vector<std::pair<std::string, std::string>>& env = {},
                 double timeout_s = 60.0) {
    return wait(start(args, env, "fg"), timeout_s, "fg");
  }

  db::Connection connect() const { return db::Connection::open(db(), db::OpenMode::read_only); }

  std::int64_t scalar(const std::string& sql) const {
    db::Connection c = connect();
    db::Statement s = c.prepare(sql);
    if (!s.step()) throw std::runtime_error("no row: " + sql);
    return s.column_int64(0);
  }
  std::string text(const std::string& sql) const {
    db::Connection c = connect();
    db::Statement s = c.prepare(sql);
    if (!s.step()) throw std::runtime_error("no row: " + sql);
    return s.column_text(0);
  }

  // Polls `condition` every 20 ms; false on timeout.
  static bool wait_until(const std::function<bool()>& condition, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      if (condition()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return condition();
  }

 private:
  std::string dir_;
  std::vector<pid_t> background_;
};

inline const std::vector<std::pair<std::string, std::string>> kFakeEnv{{"SIEVEBENCH_TEST_FAKE_SOLVER", "1"}};

// The example scene, shortened to 0.05 s (6 residual samples) and renamed.
inline nlohmann::json short_scene(const std::string& name) {
  nlohmann::json s = jobs::example_scene_json();
  s["name"] = name;
  s["run"]["simulated_time_s"] = 0.05;
  return s;
}

}  // namespace sievebench::testing
