// The CSV reader and writer (RFC 4180): quoting, round trip, line numbers in errors, and errors that
// never quote the text.
#include "jobs/io/csv.h"

#include <gtest/gtest.h>

#include <sstream>

namespace sievebench::jobs {
namespace {

std::vector<std::vector<std::string>> fields_of(std::string_view text, const CsvReadOptions& o = {}) {
  std::vector<std::vector<std::string>> out;
  for (CsvRecord& r : read_csv(text, "t.csv", o)) out.push_back(std::move(r.fields));
  return out;
}

std::string error_of(std::string_view text, const CsvReadOptions& o = {}) {
  try {
    read_csv(text, "t.csv", o);
  } catch (const CsvError& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, FieldQuotedOnlyWhenNeeded) {
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field(""), "");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(csv_field("cr\r"), "\"cr\r\"");
  EXPECT_EQ(csv_field(" spaced "), " spaced ");  // spaces are data, not quoted (RFC 4180 §2.4)
  EXPECT_EQ(csv_record({"a", "b,c", ""}), "a,\"b,c\",\n");
  std::ostringstream out;
  write_csv_record(out, {"x", "\"y\""});
  EXPECT_EQ(out.str(), "x,\"\"\"y\"\"\"\n");
}

TEST(Csv, WrittenRecordsReadBack) {
  const std::vector<std::vector<std::string>> rows{
      {"label", "note", "t_s"}, {"a,b", "say \"hi\"\nthen", "0.1"}, {"", "\r\n", " x "}, {"\"", ",", ""}};
  std::string text;
  for (const auto& r : rows) text += csv_record(r);
  EXPECT_EQ(fields_of(text), rows);
}

TEST(Csv, ReaderLineEndsBlankLinesBomAndLineNumbers) {
  const auto r = read_csv("\xEF\xBB\xBF" "a,b\r\n1,2\r\n\r\n3,\"x\ny\"\n4,5", "t.csv");
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].fields, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(r[0].line, 1);
  EXPECT_EQ(r[1].line, 2);
  EXPECT_EQ(r[2].line, 4);  // after a blank line
  EXPECT_EQ(r[2].fields, (std::vector<std::string>{"3", "x\ny"}));
  EXPECT_EQ(r[3].line, 6);  // the quoted line end counted
  EXPECT_EQ(r[3].fields, (std::vector<std::string>{"4", "5"}));
  EXPECT_EQ(fields_of(",\n"), (std::vector<std::vector<std::string>>{{"", ""}}));  // empty fields are data
  EXPECT_EQ(fields_of("\"\"\n"), (std::vector<std::vector<std::string>>{{""}}));  // a quoted empty field too
  EXPECT_TRUE(fields_of("").empty());
}

TEST(Csv, TrimAndComments) {
  CsvReadOptions o;
  o.trim = true;
  o.comments = true;
  EXPECT_EQ(fields_of("# note, with comma\n  a , \"b c\" \t,d\n   \n  # again\n1,2,3\n", o),
            (std::vector<std::vector<std::string>>{{"a", "b c", "d"}, {"1", "2", "3"}}));
  // Without the options spaces are data and '#' is an ordinary character.
  EXPECT_EQ(fields_of(" a ,#b\n"), (std::vector<std::vector<std::string>>{{" a ", "#b"}}));
}

TEST(Csv, ErrorsNameSourceAndLineAndNeverQuoteTheText) {
  EXPECT_EQ(error_of("a,b\n1,\"s3cr3t\n"), "t.csv:2: unterminated quoted field (opened on this line)");
  EXPECT_EQ(error_of("a\n\n\"x\"s3cr3t\n"), "t.csv:3: text after a closing quote");
  EXPECT_EQ(error_of("a\n\"x\ny\"s3cr3t\n"), "t.csv:3: text after a closing quote");
  const CsvError e("f.csv", 4, 2, "expected a number");
  EXPECT_STREQ(e.what(), "f.csv:4:2: expected a number");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.column(), 2);
  EXPECT_FALSE(CsvError("f.csv", 4, "x").column().has_value());
}

TEST(Csv, ReadsFromAStream) {
  std::istringstream in("h\n\"v,1\"\n");
  const auto r = read_csv(in, "s.csv");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1].fields, std::vector<std::string>{"v,1"});
}

}  // namespace
}  // namespace sievebench::jobs
