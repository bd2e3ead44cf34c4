#include "jobs/execution/slurm/json_reader.h"

#include <cmath>
#include <limits>

#include "jobs/io/problem.h"

namespace sievebench::jobs::slurm {

nlohmann::json double_to_json(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

JsonReader::JsonReader(const nlohmann::json& value, std::string pointer)
    : value_(value), pointer_(std::move(pointer)) {}

void JsonReader::fail(const std::string& message) const { throw FormatError(pointer_, message); }

void JsonReader::expect_object(std::initializer_list<std::string_view> allowed) const {
  if (!value_.is_object()) fail("expected an object");
  for (const auto& [key, v] : value_.items()) {
    bool known = false;
    for (auto a : allowed) known = known || a == key;
    if (!known) throw FormatError(pointer_ + "/" + escape_pointer_token(key), "unknown field");
  }
}

void JsonReader::expect_array() const {
  if (!value_.is_array()) fail("expected an array");
}

JsonReader JsonReader::at(std::string_view key) const {
  if (!value_.is_object()) fail("expected an object");
  const auto it = value_.find(std::string(key));
  const std::string p = pointer_ + "/" + escape_pointer_token(key);
  if (it == value_.end()) throw FormatError(p, "missing field");
  return JsonReader(*it, p);
}

JsonReader JsonReader::at(std::size_t index) const {
  expect_array();
  if (index >= value_.size()) fail("index " + std::to_string(index) + " out of range");
  return JsonReader(value_[index], pointer_ + "/" + std::to_string(index));
}

bool JsonReader::has(std::string_view key) const {
  return value_.is_object() && value_.contains(std::string(key));
}

std::size_t JsonReader::size() const {
  expect_array();
  return value_.size();
}

double JsonReader::as_double() const {
  if (value_.is_number()) return value_.get<double>();
  if (value_.is_string()) {
    const auto& s = value_.get_ref<const std::string&>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  fail("expected a number");
}

std::int64_t JsonReader::as_int64() const {
  if (value_.is_number_integer()) return value_.get<std::int64_t>();
  fail("expected an integer");
}

int JsonReader::as_int() const {
  const std::int64_t v = as_int64();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) fail("integer out of range");
  return static_cast<int>(v);
}

std::string JsonReader::as_string() const {
  if (!value_.is_string()) fail("expected a string");
  return value_.get<std::string>();
}

}  // namespace sievebench::jobs::slurm
