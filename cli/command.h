// The subcommand table of the `sievebench` binary: one row per command (cli/commands.cpp).
//
// Contract: `setup` declares the command's options on its CLI11 subcommand and returns the action to
// run after parsing. Actions return the process exit code: 0 ok, 1 failure (the error is printed to
// stderr first); usage errors are CLI11's and exit with 2.
#pragma once

#include <functional>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

namespace sievebench::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

using Action = std::function<int()>;

struct Command {
  std::string_view name;
  std::string_view summary;
  Action (*setup)(CLI::App& subcommand);
};

const std::vector<Command>& commands();

}  // namespace sievebench::cli
