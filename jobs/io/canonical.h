// Canonical JSON text and the case key of a job.
//
// The canonical text of a scene is what the queue stores and what its case key hashes, so two
// spellings of the same scene (key order, 2500 vs 2500.0, defaults written or omitted) must give the
// same text. Callers get that by canonicalising the fully defaulted scene,
// scene_to_json(parse_scene(doc)) (see canonical_scene() in jobs/documents/scene_json.h), then dumping it here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace sievebench::jobs {

// 2^53: every integer of at most this magnitude is exactly representable as a double (IEEE 754
// binary64, 53-bit significand); JSON numbers up to it may be read and written as integers.
inline constexpr double kMaxExactInteger = 9007199254740992.0;

// Compact JSON text: object keys sorted bytewise, no whitespace, strings as UTF-8 (invalid UTF-8
// throws), numbers printed so that they read back to the same double. Numbers are normalised by value:
// -0 becomes 0, and a float with an integral value of magnitude <= 2^53 is written as an integer, so
// 2500, 2500.0 and 2.5e3 all give "2500". Throws std::invalid_argument for NaN or infinity (not JSON).
std::string canonical_dump(const nlohmann::json& value);

// Lower-case hex SHA-256 of `bytes` (FIPS 180-4, via OpenSSL).
std::string sha256_hex(std::string_view bytes);

// Version tag hashed into every case key; bump it when the meaning of a scene field changes so that
// old results are not reused for new semantics.
inline constexpr std::string_view kCaseKeyTag = "sievebench-case-v1";

// Case key = sha256_hex(kCaseKeyTag + "\n" + canonical_dump(canonical_scene) + "\nseed=" + seed),
// seed in decimal. `canonical_scene` must be the fully defaulted scene JSON (scene_to_json output).
std::string case_key(const nlohmann::json& canonical_scene, std::uint64_t seed);

}  // namespace sievebench::jobs
