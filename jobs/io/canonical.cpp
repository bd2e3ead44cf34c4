#include "jobs/io/canonical.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <openssl/evp.h>

namespace sievebench::jobs {
namespace {

using nlohmann::json;

json normalised(const json& value) {
  switch (value.type()) {
    case json::value_t::object: {
      json out = json::object();
      for (const auto& [key, member] : value.items()) out[key] = normalised(member);
      return out;
    }
    case json::value_t::array: {
      json out = json::array();
      for (const json& element : value) out.push_back(normalised(element));
      return out;
    }
    case json::value_t::number_float: {
      const double v = value.get<double>();
      if (!std::isfinite(v)) throw std::invalid_argument("canonical_dump: NaN or infinity is not JSON");
      if (v == std::trunc(v) && std::fabs(v) <= kMaxExactInteger) {
        return json(static_cast<std::int64_t>(v));  // also maps -0.0 to 0
      }
      return value;
    }
    default:
      return value;
  }
}

}  // namespace

std::string canonical_dump(const nlohmann::json& value) {
  return normalised(value).dump(-1, ' ', false, json::error_handler_t::strict);
}

std::string sha256_hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("sha256_hex: OpenSSL EVP_Digest failed");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 0x0f];
  }
  return out;
}

std::string case_key(const nlohmann::json& canonical_scene, std::uint64_t seed) {
  std::string bytes(kCaseKeyTag);
  bytes += '\n';
  bytes += canonical_dump(canonical_scene);
  bytes += "\nseed=";
  bytes += std::to_string(seed);
  return sha256_hex(bytes);
}

}  // namespace sievebench::jobs
