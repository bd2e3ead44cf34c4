// Strict reading of JSON text for user documents (scenes, sweeps).
#pragma once

#include <string_view>

#include <nlohmann/json.hpp>

namespace sievebench::jobs {

// Parses RFC 8259 JSON (no comments). Throws ProblemsError (jobs/problem.h) for a syntax error (its
// byte offset in the message, pointer "") and for every duplicated object key (pointer of the key;
// nlohmann would otherwise silently keep the last value).
nlohmann::json parse_json_text(std::string_view text);

}  // namespace sievebench::jobs
