#include "cli/batch_csv.h"

#include <algorithm>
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

BatchCsv read_batch_csv(std::istream& in, const std::string& source, const std::vector<std::string>& sigma_columns) {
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
  // Per header column: -1 time, >= 0 class index, <= -2 sigma column -(k + 2).
  std::vector<int> role(header.size(), -1);
  for (const std::string& name : sigma_columns) {
    if (std::find(out.sigma_names.begin(), out.sigma_names.end(), name) == out.sigma_names.end())
      out.sigma_names.push_back(name);
  }
  for (std::size_t k = 0; k < out.sigma_names.size(); ++k) {
    const auto it = std::find(header.begin() + 1, header.end(), out.sigma_names[k]);
    if (it == header.end())
      throw CsvError(source, header_line, 0, "no column '" + out.sigma_names[k] + "' (--sigma-column)");
    role[static_cast<std::size_t>(it - header.begin())] = -static_cast<int>(k) - 2;
  }
  for (std::size_t i = 1; i < header.size(); ++i) {
    if (role[i] != -1) continue;
    role[i] = static_cast<int>(out.class_names.size());
    out.class_names.push_back(header[i]);
  }
  if (out.class_names.empty()) throw CsvError(source, header_line, 0, "no class column after t_s (only sigma columns)");
  out.remaining.resize(out.class_names.size());
  out.sigma.resize(out.sigma_names.size());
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
      const bool is_sigma = role[i] <= -2;
      if (!parse_double(fields[i], v) || !std::isfinite(v)) {
        throw CsvError(source, line_no, col,
                       is_sigma ? "expected a finite number (1-sigma uncertainty, column '" + header[i] + "')"
                                : std::string("expected a finite number"));
      }
      if (is_sigma) {
        if (!(v > 0.0))
          throw CsvError(source, line_no, col, "expected a 1-sigma uncertainty > 0 (column '" + header[i] + "')");
        out.sigma[static_cast<std::size_t>(-role[i] - 2)].push_back(v);
        continue;
      }
      if (v < 0.0) throw CsvError(source, line_no, col, "expected a value >= 0");
      if (i == 0) {
        out.t_s.push_back(v);
      } else {
        out.remaining[static_cast<std::size_t>(role[i])].push_back(v);
      }
    }
  }
  if (out.t_s.empty()) throw CsvError(source, records.back().line, 0, "no data rows after the header");
  return out;
}

}  // namespace sievebench::cli
