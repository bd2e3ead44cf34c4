#include "jobs/json_text.h"

#include <set>
#include <string>
#include <vector>

#include "jobs/problem.h"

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
    problems.push_back({"", "JSON syntax error at byte " + std::to_string(position) + ": " + ex.what(), {}});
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

}  // namespace

nlohmann::json parse_json_text(std::string_view text) {
  StrictChecker checker;
  json::sax_parse(text.begin(), text.end(), &checker, json::input_format_t::json, true, false);
  if (!checker.problems.empty()) throw ProblemsError(std::move(checker.problems));
  return json::parse(text.begin(), text.end(), nullptr, true, false);
}

}  // namespace sievebench::jobs
