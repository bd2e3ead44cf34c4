#include "jobs/io/canonical.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace sievebench::jobs {
namespace {

using nlohmann::json;

// FIPS 180-2 appendix B.1 and the empty-message digest.
TEST(Canonical, Sha256MatchesKnownVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Canonical, SortsKeysWithoutWhitespace) {
  const json j = json::parse(R"({ "b": 1, "a": [1, 2, {"z": true, "y": null}], "c": "x y" })");
  EXPECT_EQ(canonical_dump(j), R"({"a":[1,2,{"y":null,"z":true}],"b":1,"c":"x y"})");
}

TEST(Canonical, StableUnderKeyOrder) {
  EXPECT_EQ(canonical_dump(json::parse(R"({"deck": {"width_m": 0.06, "length_m": 0.06}, "name": "s"})")),
            canonical_dump(json::parse(R"({"name": "s", "deck": {"length_m": 0.06, "width_m": 0.06}})")));
}

TEST(Canonical, NormalisesNumbersByValue) {
  EXPECT_EQ(canonical_dump(json(-0.0)), "0");
  EXPECT_EQ(canonical_dump(json(2500.0)), "2500");
  EXPECT_EQ(canonical_dump(json(2500)), "2500");
  EXPECT_EQ(canonical_dump(json::parse("2.5e3")), "2500");
  EXPECT_EQ(canonical_dump(json(-3.0)), "-3");
  EXPECT_EQ(canonical_dump(json(0.1)), "0.1");
  // 2^53 + 2 is integral but beyond the exactly representable integers: stays a float.
  EXPECT_EQ(canonical_dump(json(9007199254740994.0)), json(9007199254740994.0).dump());
}

TEST(Canonical, NumbersReadBackExactly) {
  for (double v : {1.0 / 3.0, 6.76133e-6, std::numbers::pi, 1e-300, 5e-324, 1.7976931348623157e308,
                   0.30000000000000004, 2.0 / 7.0}) {
    const std::string text = canonical_dump(json(v));
    EXPECT_EQ(json::parse(text).get<double>(), v) << text;
  }
}

TEST(Canonical, RejectsNonFinite) {
  EXPECT_THROW(canonical_dump(json(std::numeric_limits<double>::quiet_NaN())), std::invalid_argument);
  EXPECT_THROW(canonical_dump(json{{"x", std::numeric_limits<double>::infinity()}}), std::invalid_argument);
}

TEST(Canonical, CaseKeyFollowsTheDocumentedFormula) {
  const json scene = json::parse(R"({"b": 2.0, "a": 1})");
  EXPECT_EQ(case_key(scene, 7), sha256_hex("sievebench-case-v1\n{\"a\":1,\"b\":2}\nseed=7"));
}

TEST(Canonical, CaseKeyDependsOnSeedAndContentOnly) {
  const json a = json::parse(R"({"motion": {"frequency_hz": 25, "type": "linear"}})");
  const json a_reordered = json::parse(R"({"motion": {"type": "linear", "frequency_hz": 25.0}})");
  const json b = json::parse(R"({"motion": {"frequency_hz": 26, "type": "linear"}})");
  EXPECT_EQ(case_key(a, 1), case_key(a_reordered, 1));
  EXPECT_NE(case_key(a, 1), case_key(a, 2));
  EXPECT_NE(case_key(a, 1), case_key(b, 1));
  EXPECT_EQ(case_key(a, 1).size(), 64u);
  EXPECT_EQ(case_key(a, 1).find_first_not_of("0123456789abcdef"), std::string::npos);
}

}  // namespace
}  // namespace sievebench::jobs
