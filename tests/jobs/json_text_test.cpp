#include "jobs/json_text.h"

#include <gtest/gtest.h>

#include "jobs/problem.h"

namespace sievebench::jobs {
namespace {

std::vector<Problem> problems_of(std::string_view text) {
  try {
    parse_json_text(text);
  } catch (const ProblemsError& e) {
    return e.problems();
  }
  return {};
}

TEST(JsonText, ParsesValidText) {
  const nlohmann::json j = parse_json_text(R"({"a": [1, {"b": "c"}], "d": null})");
  EXPECT_EQ(j["a"][1]["b"], "c");
}

TEST(JsonText, SyntaxErrorNamesTheByteOffset) {
  // The stray '}' is byte 9 (1-based count of characters read when the error is detected).
  const auto problems = problems_of(R"({"a": 1,})");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].pointer, "");
  EXPECT_NE(problems[0].message.find("byte 9"), std::string::npos) << problems[0].message;
}

TEST(JsonText, CommentsAndTrailingGarbageAreErrors) {
  EXPECT_EQ(problems_of("{\"a\": 1} // note").size(), 1u);
  EXPECT_EQ(problems_of("{\"a\": 1} x").size(), 1u);
  EXPECT_EQ(problems_of("").size(), 1u);
}

TEST(JsonText, DuplicateKeysAreReportedWithTheirPointers) {
  const auto problems = problems_of(R"({"x": [5, {"k": 1, "k": 2}], "y": 1, "y": 2, "a/b": {"z": 0, "z": 0}})");
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].pointer, "/x/1/k");
  EXPECT_EQ(problems[1].pointer, "/y");
  EXPECT_EQ(problems[2].pointer, "/a~1b/z");
}

TEST(JsonText, SameKeyInDifferentObjectsIsFine) {
  EXPECT_TRUE(problems_of(R"([{"k": 1}, {"k": 2}, {"o": {"k": 3}, "k": 4}])").empty());
}

}  // namespace
}  // namespace sievebench::jobs
