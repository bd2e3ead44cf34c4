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
// Optional column groups after the six required ones, each complete and in this order within the group.
struct Group {
  std::array<std::string_view, 4> names;
  int size;
  std::array<double solver::PlacedParticle::*, 4> fields;
};
constexpr Group kGroups[] = {
    {{"qw", "qx", "qy", "qz"}, 4, {&solver::PlacedParticle::qw, &solver::PlacedParticle::qx, &solver::PlacedParticle::qy, &solver::PlacedParticle::qz}},
    {{"vx_m_s", "vy_m_s", "vz_m_s", ""}, 3, {&solver::PlacedParticle::vx_m_s, &solver::PlacedParticle::vy_m_s, &solver::PlacedParticle::vz_m_s, nullptr}},
    {{"wx_rad_s", "wy_rad_s", "wz_rad_s", ""}, 3,
     {&solver::PlacedParticle::wx_rad_s, &solver::PlacedParticle::wy_rad_s, &solver::PlacedParticle::wz_rad_s, nullptr}},
};
constexpr const char* kHeader = "expected the header 'id,type,d_m,x_m,y_m,z_m'";
constexpr const char* kGroupsHelp =
    " followed only by the complete groups 'qw,qx,qy,qz', 'vx_m_s,vy_m_s,vz_m_s', 'wx_rad_s,wy_rad_s,wz_rad_s'";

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
  std::vector<std::string> names;                       // column names of the header
  std::vector<double solver::PlacedParticle::*> extra;  // fields of the optional columns, in column order
  {
    const std::vector<std::string>& fields = records.front().fields;
    bool ok = fields.size() >= kColumns.size();
    for (size_t k = 0; ok && k < kColumns.size(); ++k) ok = fields[k] == kColumns[k];
    const bool base_ok = ok;
    size_t at = kColumns.size();
    bool used[std::size(kGroups)] = {};
    while (ok && at < fields.size()) {
      ok = false;
      for (size_t g = 0; g < std::size(kGroups) && !ok; ++g) {
        const Group& group = kGroups[g];
        if (used[g] || fields[at] != group.names[0] || at + static_cast<size_t>(group.size) > fields.size()) continue;
        bool match = true;
        for (int m = 1; m < group.size && match; ++m)
          match = fields[at + static_cast<size_t>(m)] == group.names[static_cast<size_t>(m)];
        if (!match) continue;
        for (int m = 0; m < group.size; ++m) extra.push_back(group.fields[static_cast<size_t>(m)]);
        at += static_cast<size_t>(group.size);
        used[g] = ok = true;
      }
    }
    if (!ok) fail(source_name, records.front().line, "", std::string(kHeader) + (base_ok ? kGroupsHelp : ""));
    names = fields;
  }
  std::set<long long> ids;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const std::vector<std::string>& fields = records[r].fields;
    const int line_no = records[r].line;
    if (fields.size() != names.size()) {
      fail(source_name, line_no, fields.size() > names.size() ? names.back() : names[fields.size()],
           "expected " + std::to_string(names.size()) + " columns, got " + std::to_string(fields.size()));
    }
    const long long id = parse_int(fields[0], source_name, line_no, kColumns[0]);
    const long long type = parse_int(fields[1], source_name, line_no, kColumns[1]);
    solver::PlacedParticle p;
    p.diameter_m = parse_double(fields[2], source_name, line_no, kColumns[2]);
    p.x_m = parse_double(fields[3], source_name, line_no, kColumns[3]);
    p.y_m = parse_double(fields[4], source_name, line_no, kColumns[4]);
    p.z_m = parse_double(fields[5], source_name, line_no, kColumns[5]);
    for (size_t k = 0; k < extra.size(); ++k)
      p.*extra[k] = parse_double(fields[kColumns.size() + k], source_name, line_no, names[kColumns.size() + k]);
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
