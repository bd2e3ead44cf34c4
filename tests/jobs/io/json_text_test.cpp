#include "jobs/io/json_text.h"

#include <gtest/gtest.h>

#include "jobs/io/problem.h"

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

// The document may be any file the user named: the message says where and what kind of error, never
// the text read (nlohmann's own message quotes it: "last read: 'root:x:0:0:...'").
TEST(JsonText, SyntaxErrorNeverQuotesTheText) {
  for (const std::string text : {"root:s3cr3t:0:0:root:/root:/bin/bash\n", "{\"a\": s3cr3t}", "{\"a\": \"s3cr3t",
                                 "[1, 2,\n 3 s3cr3t]", "{\"s3cr3t\" 1}", "\"s3cr3t\\q\""}) {
    const auto problems = problems_of(text);
    ASSERT_EQ(problems.size(), 1u) << text;
    const std::string& m = problems[0].message;
    EXPECT_EQ(m.rfind("JSON syntax error at line ", 0), 0u) << m;
    EXPECT_NE(m.find("(byte "), std::string::npos) << m;
    EXPECT_EQ(m.find("s3cr3t"), std::string::npos) << m;
    EXPECT_EQ(m.find("root"), std::string::npos) << m;
  }
  const auto second_line = problems_of("[1,\n 2 x]");
  ASSERT_EQ(second_line.size(), 1u);
  EXPECT_EQ(second_line[0].message.rfind("JSON syntax error at line 2, column ", 0), 0u) << second_line[0].message;
  EXPECT_THROW(parse_json_file_text("{s3cr3t", "f.json"), std::runtime_error);
  try {
    parse_json_file_text("{s3cr3t", "f.json");
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("f.json: JSON syntax error at line 1, column 2 (byte 2)", 0), 0u) << e.what();
    EXPECT_EQ(std::string(e.what()).find("s3cr3t"), std::string::npos) << e.what();
  }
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
