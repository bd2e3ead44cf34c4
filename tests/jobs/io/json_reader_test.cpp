// The validating JSON reader: the same checks under both error policies (collect every problem of a
// user document; throw the first problem of a file we wrote), and the strict typed cursor.
#include "jobs/io/json_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sievebench::jobs {
namespace {

using nlohmann::json;

const json kDoc = json::parse(R"({"n": -1, "i": 2.5, "s": 3, "extra": true, "sub": {"x": "y"}})");

TEST(JsonReader, CollectPolicyFindsEveryProblemAndContinues) {
  Reader r;
  Obj o(r, &kDoc, "");
  EXPECT_FALSE(o.number("n", kPositive).has_value());
  EXPECT_FALSE(o.integer("i", 0, 10).has_value());
  EXPECT_FALSE(o.string("s").has_value());
  EXPECT_FALSE(o.number("missing", kPositive, true).has_value());
  o.find("sub");
  o.finish();
  ASSERT_EQ(r.problems.size(), 5u);
  EXPECT_EQ(r.problems[0].pointer, "/n");
  EXPECT_EQ(r.problems[0].message, "must be > 0, got -1");
  EXPECT_EQ(r.problems[1].pointer, "/i");
  EXPECT_EQ(r.problems[2].pointer, "/s");
  EXPECT_EQ(r.problems[3].pointer, "/missing");
  EXPECT_EQ(r.problems[4].pointer, "/extra");
  EXPECT_EQ(r.problems[4].message.rfind(kUnknownKeyMessage, 0), 0u);
}

TEST(JsonReader, ThrowFirstPolicyStopsAtTheFirstProblemWithItsPointer) {
  Reader r{ReadPolicy::throw_first, {}};
  Obj o(r, &kDoc, "/doc");
  try {
    o.number("n", kPositive);
    FAIL() << "no FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.pointer(), "/doc/n");
    EXPECT_EQ(e.detail(), "must be > 0, got -1");
    EXPECT_STREQ(e.what(), "/doc/n: must be > 0, got -1");
  }
  EXPECT_TRUE(r.problems.empty());
  EXPECT_STREQ(FormatError("", "bad").what(), "(document): bad");
}

TEST(JsonReader, StrictCursorNamesTheOffendingField) {
  const auto pointer_of = [](const auto& read) -> std::string {
    try {
      read();
    } catch (const FormatError& e) {
      return e.pointer();
    }
    return "(no error)";
  };
  const JsonReader doc(kDoc, "");
  EXPECT_EQ(pointer_of([&] { doc.expect_object({"n", "i", "s", "sub"}); }), "/extra");
  EXPECT_NO_THROW(doc.expect_object({"n", "i", "s", "sub", "extra"}));
  EXPECT_EQ(pointer_of([&] { doc.at("nope"); }), "/nope");
  EXPECT_EQ(pointer_of([&] { doc.at("sub").at("x").as_double(); }), "/sub/x");
  EXPECT_EQ(pointer_of([&] { doc.at("i").as_int64(); }), "/i");
  EXPECT_EQ(pointer_of([&] { doc.at("s").as_string(); }), "/s");
  EXPECT_EQ(pointer_of([&] { doc.at("sub").expect_array(); }), "/sub");
  EXPECT_EQ(doc.at("n").as_int(), -1);
  EXPECT_EQ(doc.at("sub").at("x").as_string(), "y");
  const json big = json::parse(R"({"v": 3000000000, "a": [1]})");
  EXPECT_EQ(JsonReader(big, "").at("v").as_int64(), 3000000000);
  EXPECT_EQ(pointer_of([&] { JsonReader(big, "").at("v").as_int(); }), "/v");
  EXPECT_EQ(pointer_of([&] { JsonReader(big, "").at("a").at(std::size_t{1}); }), "/a");
  EXPECT_EQ(JsonReader(big, "").at("a").size(), 1u);
}

TEST(JsonReader, DoublesRoundTripIncludingNonFinite) {
  for (double v : {0.1 + 0.2, -1e-300, std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    const json j = double_to_json(v);
    EXPECT_EQ(JsonReader(j, "").as_double(), v);
  }
  EXPECT_TRUE(std::isnan(JsonReader(double_to_json(std::nan("")), "").as_double()));
  EXPECT_EQ(double_to_json(std::nan("")), "nan");
}

}  // namespace
}  // namespace sievebench::jobs
