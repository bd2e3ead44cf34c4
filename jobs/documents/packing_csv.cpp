#include "jobs/documents/packing_csv.h"

#include <array>
#include <charconv>
#include <cmath>
#include <set>
#include <string_view>
#include <vector>

#include "jobs/io/csv.h"

namespace sievebench::jobs {

namespace {

constexpr std::array<std::string_view, 6> kColumns{"id", "type", "d_m", "x_m", "y_m", "z_m"};

[[noreturn]] void fail(const std::string& source, int line, std::string_view column, const std::string& what) {
  throw CsvError(source, line, column.empty() ? what : "column '" + std::string(column) + "': " + what);
}

long long parse_int(std::string_view s, const std::string& source, int line, std::string_view column) {
  long long v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size())
    fail(source, line, column, "expected an integer");
  return v;
}

double parse_double(std::string_view s, const std::string& source, int line, std::string_view column) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size())
    fail(source, line, column, "expected a number");
  if (!std::isfinite(v)) fail(source, line, column, "value is not finite");
  return v;
}

}  // namespace

solver::ImportedPacking read_packing_csv(std::istream& in, const std::string& source_name) {
  solver::ImportedPacking packing;
  packing.source = source_name;
  CsvReadOptions options;
  options.trim = true;
  const std::vector<CsvRecord> records = read_csv(in, source_name, options);
  if (records.empty()) fail(source_name, 1, "", "missing header 'id,type,d_m,x_m,y_m,z_m'");
  {
    const std::vector<std::string>& header = records.front().fields;
    bool ok = header.size() == kColumns.size();
    for (std::size_t k = 0; ok && k < kColumns.size(); ++k) ok = header[k] == kColumns[k];
    if (!ok) fail(source_name, records.front().line, "", "expected the header 'id,type,d_m,x_m,y_m,z_m'");
  }
  std::set<long long> ids;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const std::vector<std::string>& fields = records[r].fields;
    const int line_no = records[r].line;
    if (fields.size() != kColumns.size()) {
      fail(source_name, line_no, fields.size() > kColumns.size() ? "z_m" : kColumns[fields.size()],
           "expected 6 columns, got " + std::to_string(fields.size()));
    }
    const long long id = parse_int(fields[0], source_name, line_no, kColumns[0]);
    const long long type = parse_int(fields[1], source_name, line_no, kColumns[1]);
    solver::PlacedParticle p;
    p.diameter_m = parse_double(fields[2], source_name, line_no, kColumns[2]);
    p.x_m = parse_double(fields[3], source_name, line_no, kColumns[3]);
    p.y_m = parse_double(fields[4], source_name, line_no, kColumns[4]);
    p.z_m = parse_double(fields[5], source_name, line_no, kColumns[5]);
    if (id < 0 || id > 2147483647) fail(source_name, line_no, kColumns[0], "id out of range");
    if (!ids.insert(id).second) fail(source_name, line_no, kColumns[0], "duplicate id " + std::to_string(id));
    if (type < 1 || type > 1000000) fail(source_name, line_no, kColumns[1], "type must be a 1-based class index");
    if (!(p.diameter_m > 0.0)) fail(source_name, line_no, kColumns[2], "diameter must be > 0");
    p.id = static_cast<int>(id);
    p.size_class = static_cast<int>(type - 1);
    packing.particles.push_back(p);
  }
  return packing;
}

}  // namespace sievebench::jobs
