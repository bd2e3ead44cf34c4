#include "cli/batch_csv.h"

#include <charconv>
#include <cmath>
#include <set>

#include "jobs/io/csv.h"

namespace sievebench::cli {
namespace {

using jobs::CsvError;

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  if (*b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && p == e;
}

}  // namespace

BatchCsv read_batch_csv(std::istream& in, const std::string& source) {
  jobs::CsvReadOptions options;
  options.trim = true;
  options.comments = true;
  const std::vector<jobs::CsvRecord> records = jobs::read_csv(in, source, options);
  if (records.empty()) throw CsvError(source, 1, 0, "empty file: expected a header 't_s,<class>,...'");
  BatchCsv out;
  const std::vector<std::string>& header = records.front().fields;
  const int header_line = records.front().line;
  if (header[0] != "t_s") {
    throw CsvError(source, header_line, 1, "expected a header whose first column is 't_s' (time in seconds)");
  }
  if (header.size() < 2) throw CsvError(source, header_line, 0, "no class column after t_s");
  std::set<std::string> seen;
  for (std::size_t i = 1; i < header.size(); ++i) {
    if (header[i].empty()) throw CsvError(source, header_line, static_cast<int>(i + 1), "empty class column name");
    if (!seen.insert(header[i]).second) {
      throw CsvError(source, header_line, static_cast<int>(i + 1),
                     "duplicate class column name (same as an earlier column)");
    }
  }
  out.class_names.assign(header.begin() + 1, header.end());
  out.remaining.resize(out.class_names.size());
  for (std::size_t r = 1; r < records.size(); ++r) {
    const std::vector<std::string>& fields = records[r].fields;
    const int line_no = records[r].line;
    if (fields.size() != header.size()) {
      throw CsvError(source, line_no, 0,
                     "expected " + std::to_string(header.size()) + " fields, got " + std::to_string(fields.size()));
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      double v = 0.0;
      const int col = static_cast<int>(i + 1);
      if (!parse_double(fields[i], v) || !std::isfinite(v)) {
        throw CsvError(source, line_no, col, "expected a finite number");
      }
      if (v < 0.0) throw CsvError(source, line_no, col, "expected a value >= 0");
      if (i == 0) {
        out.t_s.push_back(v);
      } else {
        out.remaining[i - 1].push_back(v);
      }
    }
  }
  if (out.t_s.empty()) throw CsvError(source, records.back().line, 0, "no data rows after the header");
  return out;
}

}  // namespace sievebench::cli
