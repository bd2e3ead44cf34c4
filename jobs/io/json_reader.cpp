#include "jobs/io/json_reader.h"

#include <cmath>

#include "jobs/io/canonical.h"

namespace sievebench::jobs {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string join_keys(const std::set<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace

std::string number_text(double v) {
  // Integral values as integers ("1", not "1.0"); others in the shortest round-trip form.
  if (std::isfinite(v) && v == std::trunc(v) && std::fabs(v) < 1e15) {
    return std::to_string(static_cast<long long>(v));
  }
  return json(v).dump();
}

std::optional<std::string> range_violation(double v, const Range& r) {
  const bool lo_ok = r.lo_open ? v > r.lo : v >= r.lo;
  const bool hi_ok = r.hi_open ? v < r.hi : v <= r.hi;
  if (lo_ok && hi_ok) return std::nullopt;
  std::string rule;
  if (r.hi == kInf) {
    rule = std::string(r.lo_open ? "> " : ">= ") + number_text(r.lo);
  } else if (r.lo == -kInf) {
    rule = std::string(r.hi_open ? "< " : "<= ") + number_text(r.hi);
  } else {
    rule = std::string("in ") + (r.lo_open ? "(" : "[") + number_text(r.lo) + ", " + number_text(r.hi) +
           (r.hi_open ? ")" : "]");
  }
  return "must be " + rule + ", got " + number_text(v);
}

std::optional<double> read_number(Reader& r, const json& v, const std::string& pointer, const Range& range) {
  if (!v.is_number()) {
    r.add(pointer, std::string("expected a number, got ") + v.type_name());
    return std::nullopt;
  }
  const double x = v.get<double>();
  if (!std::isfinite(x)) {
    r.add(pointer, "must be finite");
    return std::nullopt;
  }
  if (auto bad = range_violation(x, range)) {
    r.add(pointer, *bad);
    return std::nullopt;
  }
  return x;
}

std::optional<std::int64_t> read_integer(Reader& r, const json& v, const std::string& pointer, std::int64_t lo,
                                         std::int64_t hi) {
  std::optional<std::int64_t> value;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      value = static_cast<std::int64_t>(u);
    }
  } else if (v.is_number_integer()) {
    value = v.get<std::int64_t>();
  } else if (v.is_number_float()) {
    const double x = v.get<double>();
    if (!(std::isfinite(x) && x == std::trunc(x) && std::fabs(x) <= kMaxExactInteger)) {
      r.add(pointer, "expected an integer, got " + number_text(x));
      return std::nullopt;
    }
    value = static_cast<std::int64_t>(x);
  } else {
    r.add(pointer, std::string("expected an integer, got ") + v.type_name());
    return std::nullopt;
  }
  if (!value || *value < lo || *value > hi) {
    r.add(pointer, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
    return std::nullopt;
  }
  return value;
}

Obj::Obj(Reader& reader, const json* value, std::string pointer) : r_(reader), pointer_(std::move(pointer)) {
  if (value == nullptr) return;
  if (value->is_object()) {
    j_ = value;
  } else {
    r_.add(pointer_, std::string("expected an object, got ") + value->type_name());
  }
}

const json* Obj::find(std::string_view key) {
  known_.emplace(key);
  if (j_ == nullptr) return nullptr;
  auto it = j_->find(std::string(key));
  return it == j_->end() ? nullptr : &*it;
}

const json* Obj::require(std::string_view key) {
  const json* v = find(key);
  if (v == nullptr && j_ != nullptr) r_.add(at(key), "required key is missing");
  return v;
}

std::optional<double> Obj::number(std::string_view key, const Range& range, bool required) {
  const json* v = required ? require(key) : find(key);
  if (v == nullptr) return std::nullopt;
  return read_number(r_, *v, at(key), range);
}

std::optional<std::int64_t> Obj::integer(std::string_view key, std::int64_t lo, std::int64_t hi, bool required) {
  const json* v = required ? require(key) : find(key);
  if (v == nullptr) return std::nullopt;
  return read_integer(r_, *v, at(key), lo, hi);
}

bool Obj::boolean_or(std::string_view key, bool fallback) {
  const json* v = find(key);
  if (v == nullptr) return fallback;
  if (!v->is_boolean()) {
    r_.add(at(key), std::string("expected true or false, got ") + v->type_name());
    return fallback;
  }
  return v->get<bool>();
}

std::optional<std::string> Obj::string(std::string_view key, bool required) {
  const json* v = required ? require(key) : find(key);
  if (v == nullptr) return std::nullopt;
  if (!v->is_string()) {
    r_.add(at(key), std::string("expected a string, got ") + v->type_name());
    return std::nullopt;
  }
  return v->get<std::string>();
}

void Obj::finish() {
  if (j_ == nullptr) return;
  for (const auto& [key, value] : j_->items()) {
    if (known_.count(key) == 0) {
      r_.add(at(key), std::string(kUnknownKeyMessage) + "; allowed here: " + join_keys(known_));
    }
  }
}

nlohmann::json double_to_json(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

JsonReader::JsonReader(const json& value, std::string pointer) : value_(value), pointer_(std::move(pointer)) {}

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

bool JsonReader::has(std::string_view key) const { return value_.is_object() && value_.contains(std::string(key)); }

std::size_t JsonReader::size() const {
  expect_array();
  return value_.size();
}

double JsonReader::as_double() const {
  if (value_.is_number()) return value_.get<double>();
  if (value_.is_string()) {
    const auto& s = value_.get_ref<const std::string&>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return kInf;
    if (s == "-inf") return -kInf;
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

}  // namespace sievebench::jobs
