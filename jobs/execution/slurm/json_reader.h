// Strict typed access to a JSON object for the file formats of jobs/slurm (internal): every
// missing, mistyped or unknown field throws FormatError with its JSON Pointer.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "jobs/execution/slurm/format_error.h"

namespace sievebench::jobs::slurm {

// Doubles as JSON: finite values as numbers (nlohmann prints the shortest text that reads back to
// the same double); NaN and +-infinity, which JSON lacks, as the strings "nan", "inf", "-inf".
nlohmann::json double_to_json(double value);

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

  double as_double() const;                    // number or "nan"/"inf"/"-inf"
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

}  // namespace sievebench::jobs::slurm
