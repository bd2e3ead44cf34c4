#include "cli/submit_output.h"

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/table.h"

namespace sievebench::cli {

void print_submit_report(const jobs::SubmitReport& r, const std::string& db_path, std::ostream& out,
                         std::ostream& err) {
  for (const std::string& w : r.warnings) err << "warning: " << w << "\n";
  out << (r.dry_run ? "dry run: sweep '" : "sweep '") << r.sweep_name << "'";
  if (r.sweep_id) out << " (id " << r.sweep_id->value << ")";
  out << ": " << r.n_jobs << " jobs (" << r.n_points << " points), ";
  if (r.dry_run) {
    out << r.n_new << " would be new, " << r.n_existing << " already present";
    out << (r.sweep_created ? "; the sweep would be created in " : "; sweep exists in ") << db_path << "\n";
  } else {
    out << r.n_new << " new, " << r.n_existing << " already present"
        << (r.sweep_created ? " (new sweep in " : r.appended ? " (appended to the sweep in " : " (existing sweep in ")
        << db_path << ")\n";
  }
  if (r.appended) {
    out << (r.dry_run ? "--append: the stored spec would grow" : "--append: the stored spec grew")
        << " to the union of its and the file's axis values and seeds\n";
  }
  for (const std::string& line : r.ignored) out << "ignored by --append (the stored value stays): " << line << "\n";
  if (!r.dry_run || r.cases.empty()) return;
  // The cases: the axes in the order of the first case's object (the sweep's axis paths).
  std::vector<std::string> axes;
  for (const auto& [k, v] : r.cases.front().axes.items()) axes.push_back(k);
  std::vector<std::string> columns{"case"};
  columns.insert(columns.end(), axes.begin(), axes.end());
  for (const char* c : {"seed", "state", "case_key"}) columns.emplace_back(c);
  Table t{columns, {}};
  std::int64_t n = 0;
  for (const jobs::SubmitCase& c : r.cases) {
    std::vector<Cell> row{++n};
    for (const std::string& a : axes) {
      const nlohmann::json v = c.axes.contains(a) ? c.axes[a] : nlohmann::json();
      if (v.is_number()) row.emplace_back(v.get<double>());
      else if (v.is_string()) row.emplace_back(v.get<std::string>());
      else if (v.is_null()) row.emplace_back();
      else row.emplace_back(v.dump());
    }
    row.emplace_back(static_cast<std::int64_t>(c.seed));
    row.emplace_back(std::string(c.present ? "present" : "new"));
    row.emplace_back(c.case_key);
    t.rows.push_back(std::move(row));
  }
  out << "\n";
  print_table(t, Format::table, out);
}

void print_problems(const std::string& file, const jobs::ProblemsError& e, std::ostream& out) {
  const auto& problems = e.problems();
  out << file << ": " << problems.size() << (problems.size() == 1 ? " problem" : " problems")
      << " (nothing submitted)\n";
  for (const jobs::Problem& p : problems) out << "  " << jobs::format_problem(p) << "\n";
}

}  // namespace sievebench::cli
