// The validating JSON reader (jobs-internal): typed reads that name the JSON Pointer of every bad value.
//
// Two error policies, one set of checks:
// * ReadPolicy::collect (user documents: scenes, sweeps): readers never throw for bad input; each
//   problem goes into Reader::problems with the JSON Pointer of the offending value, and the read
//   returns std::nullopt (or the fallback) so that parsing continues and every problem of a
//   document is found in one pass (the caller then throws ProblemsError).
// * ReadPolicy::throw_first (files this program wrote itself: Slurm manifests, result files, done
//   markers): the first problem throws FormatError with its pointer; JsonReader below is the typed
//   cursor for that policy.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "jobs/io/problem.h"

namespace sievebench::jobs {

// Shortest text that reads back to the same double (as in JSON output).
std::string number_text(double v);

// Admissible interval of a number; open or closed at each end.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
};
inline constexpr Range kAnyFinite{};
inline constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true, false};
inline constexpr Range kNonNegative{0.0, std::numeric_limits<double>::infinity(), false, false};
inline constexpr Range kUnitOpenClosed{0.0, 1.0, true, false};

// "must be > 0, got -1" when v is outside r.
std::optional<std::string> range_violation(double v, const Range& r);

// Message prefix of the problem for a key the layout does not have at that place.
inline constexpr std::string_view kUnknownKeyMessage = "unknown key";

enum class ReadPolicy { collect, throw_first };

struct Reader {
  ReadPolicy policy = ReadPolicy::collect;
  std::vector<Problem> problems;
  void add(std::string pointer, std::string message) {
    if (policy == ReadPolicy::throw_first) throw FormatError(std::move(pointer), std::move(message));
    problems.push_back({std::move(pointer), std::move(message), {}});
  }
};

// A finite number in `range`.
std::optional<double> read_number(Reader& r, const nlohmann::json& v, const std::string& pointer,
                                  const Range& range);

// An integer in [lo, hi]; integral floats up to 2^53 count as integers (values from a sweep's
// linspace arrive as floats).
std::optional<std::int64_t> read_integer(Reader& r, const nlohmann::json& v, const std::string& pointer,
                                         std::int64_t lo, std::int64_t hi);

// A JSON object being read: remembers which keys the layout asked for, so that finish() reports
// every other key as unknown. Built from a non-object it reports that once and then reads as empty;
// built from nullptr (an absent optional object) it reads as empty silently.
class Obj {
 public:
  Obj(Reader& reader, const nlohmann::json* value, std::string pointer);

  bool valid() const { return j_ != nullptr; }
  const std::string& pointer() const { return pointer_; }
  std::string at(std::string_view key) const { return pointer_ + "/" + escape_pointer_token(key); }
  Reader& reader() { return r_; }

  // Marks `key` as part of the layout; nullptr if absent.
  const nlohmann::json* find(std::string_view key);
  bool has(std::string_view key) { return find(key) != nullptr; }
  // As find, with a "required key is missing" problem when absent.
  const nlohmann::json* require(std::string_view key);

  std::optional<double> number(std::string_view key, const Range& range, bool required = false);
  double number_or(std::string_view key, double fallback, const Range& range) {
    return number(key, range).value_or(fallback);
  }
  std::optional<std::int64_t> integer(std::string_view key, std::int64_t lo, std::int64_t hi,
                                      bool required = false);
  bool boolean_or(std::string_view key, bool fallback);
  std::optional<std::string> string(std::string_view key, bool required = false);

  // Reports every key the layout did not ask for (message starts with kUnknownKeyMessage).
  void finish();

 private:
  Reader& r_;
  const nlohmann::json* j_ = nullptr;
  std::string pointer_;
  std::set<std::string> known_;
};

// Doubles as JSON: finite values as numbers (nlohmann prints the shortest text that reads back to
// the same double); NaN and +-infinity, which JSON lacks, as the strings "nan", "inf", "-inf".
nlohmann::json double_to_json(double value);

// Strict typed access to a JSON value (ReadPolicy::throw_first): every missing, mistyped or unknown
// field throws FormatError with its JSON Pointer. Holds a reference: `value` must outlive it.
class JsonReader {
 public:
  JsonReader(const nlohmann::json& value, std::string pointer);

  // Throws unless the value is an object whose keys are all in `allowed`.
  void expect_object(std::initializer_list<std::string_view> allowed) const;
  // Throws unless the value is an array.
  void expect_array() const;

  JsonReader at(std::string_view key) const;   // object member (missing -> error)
  JsonReader at(std::size_t index) const;      // array element
  bool has(std::string_view key) const;
  std::size_t size() const;                    // array size
  bool is_null() const { return value_.is_null(); }

  double as_double() const;                    // number or "nan"/"inf"/"-inf" (double_to_json)
  std::int64_t as_int64() const;
  int as_int() const;
  std::string as_string() const;
  const nlohmann::json& raw() const { return value_; }
  const std::string& pointer() const { return pointer_; }

  [[noreturn]] void fail(const std::string& message) const;

 private:
  const nlohmann::json& value_;
  std::string pointer_;
};

}  // namespace sievebench::jobs
