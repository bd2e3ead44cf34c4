// Strict reading of JSON text for user documents (scenes, sweeps).
#pragma once

#include <string_view>

#include <nlohmann/json.hpp>

namespace sievebench::jobs {

// Parses RFC 8259 JSON (no comments). Throws ProblemsError (jobs/io/problem.h) for a syntax error
// (json_syntax_message, pointer "") and for every duplicated object key (pointer of the key;
// nlohmann would otherwise silently keep the last value).
nlohmann::json parse_json_text(std::string_view text);

// "JSON syntax error at line L, column C (byte B): syntax error while parsing value - invalid
// literal": where and what kind of error, never the text read (nlohmann's "; last read: '...'" part
// is dropped), so that reading a file that is not JSON does not echo its content. `byte` is the
// error's 1-based byte position (nlohmann's parse_error::byte).
std::string json_syntax_message(const nlohmann::detail::exception& error, std::size_t byte);

// Ordinary (non-strict) parse of a file's text for the program's own formats; a syntax error throws
// std::runtime_error "<source>: <json_syntax_message>".
nlohmann::json parse_json_file_text(std::string_view text, const std::string& source);

}  // namespace sievebench::jobs
