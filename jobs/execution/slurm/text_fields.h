// Small text helpers shared by the Slurm output parsers (internal to jobs/slurm).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace sievebench::jobs::slurm {

// Strips ASCII whitespace at both ends.
std::string_view trim(std::string_view text);

// Splits at every `sep`; keeps empty fields ("a||b" -> "a", "", "b").
std::vector<std::string_view> split(std::string_view text, char sep);

// Non-empty lines without their '\n' (and a trailing '\r'); blank lines are dropped.
std::vector<std::string_view> lines(std::string_view text);

// Whole-field decimal integer (optional leading '-'); nullopt for anything else.
std::optional<std::int64_t> parse_int(std::string_view text);

}  // namespace sievebench::jobs::slurm
