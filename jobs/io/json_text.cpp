#include "jobs/io/json_text.h"

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "jobs/io/problem.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

// SAX pass that only checks syntax and key uniqueness while tracking the JSON Pointer of the value
// being read; the DOM is built by a second, ordinary parse.
class StrictChecker {
 public:
  std::vector<Problem> problems;

  bool null() { return value(); }
  bool boolean(bool) { return value(); }
  bool number_integer(json::number_integer_t) { return value(); }
  bool number_unsigned(json::number_unsigned_t) { return value(); }
  bool number_float(json::number_float_t, const json::string_t&) { return value(); }
  bool string(json::string_t&) { return value(); }
  bool binary(json::binary_t&) { return value(); }
  bool start_object(std::size_t) {
    value();
    frames_.push_back({true, {}, {}, 0});
    return true;
  }
  bool key(json::string_t& key) {
    Frame& top = frames_.back();
    top.key = key;
    if (!top.keys.insert(key).second) {
      problems.push_back({current_pointer(), "duplicate key \"" + key + "\"", {}});
    }
    return true;
  }
  bool end_object() {
    frames_.pop_back();
    return true;
  }
  bool start_array(std::size_t) {
    value();
    frames_.push_back({false, {}, {}, 0});
    return true;
  }
  bool end_array() {
    frames_.pop_back();
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) {
    problems.push_back({"", json_syntax_message(ex, position), {}});
    return false;
  }

 private:
  struct Frame {
    bool is_object;
    std::set<std::string> keys;
    std::string key;         // object: key of the member being read
    std::size_t next_index;  // array: index of the next element
  };

  bool value() {
    if (!frames_.empty() && !frames_.back().is_object) ++frames_.back().next_index;
    return true;
  }

  std::string current_pointer() const {
    std::string out;
    for (const Frame& f : frames_) {
      out += '/';
      out += f.is_object ? escape_pointer_token(f.key) : std::to_string(f.next_index - 1);
    }
    return out;
  }

  std::vector<Frame> frames_;
};

// nlohmann's token names (lexer::token_type_name), the only text allowed after "; expected ".
bool token_name(std::string_view s) {
  static constexpr std::string_view kNames[] = {
      "<uninitialized>", "true literal", "false literal", "null literal", "string literal", "number literal",
      "'['",             "'{'",          "']'",           "'}'",          "':'",            "','",
      "<parse error>",   "end of input", "'[', '{', or a literal", "unknown token"};
  for (std::string_view n : kNames) {
    if (s == n) return true;
  }
  return false;
}

}  // namespace

std::string json_syntax_message(const nlohmann::detail::exception& error, std::size_t byte) {
  // what() = "[json.exception.parse_error.101] parse error at line 1, column 2: <description>", the
  // description "syntax error while parsing <context> - <problem>[; last read: '<text>'][; expected <token>]".
  const std::string what = error.what();
  std::string where = "at byte " + std::to_string(byte);
  const std::size_t at = what.find(" at line ");
  const std::size_t colon = what.find(": ", at == std::string::npos ? 0 : at);
  if (at != std::string::npos && colon != std::string::npos) where = what.substr(at + 1, colon - at - 1) + " (byte " + std::to_string(byte) + ")";
  std::string description = colon == std::string::npos ? std::string() : what.substr(colon + 2);
  const std::size_t last_read = description.find("; last read: ");
  if (last_read != std::string::npos) {
    std::string expected;
    const std::size_t e = description.rfind("; expected ");
    if (e != std::string::npos && e > last_read && token_name(std::string_view(description).substr(e + 11))) {
      expected = description.substr(e);
    }
    description = description.substr(0, last_read) + expected;
  }
  return "JSON syntax error " + where + (description.empty() ? std::string() : ": " + description);
}

nlohmann::json parse_json_file_text(std::string_view text, const std::string& source) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw std::runtime_error(source + ": " + json_syntax_message(e, e.byte));
  }
}

nlohmann::json parse_json_text(std::string_view text) {
  StrictChecker checker;
  json::sax_parse(text.begin(), text.end(), &checker, json::input_format_t::json, true, false);
  if (!checker.problems.empty()) throw ProblemsError(std::move(checker.problems));
  return json::parse(text.begin(), text.end(), nullptr, true, false);
}

}  // namespace sievebench::jobs
