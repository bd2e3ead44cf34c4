#include "jobs/charts/chart_table.h"

#include <cmath>
#include <stdexcept>

#include "jobs/io/csv.h"
#include "jobs/io/json_reader.h"

namespace sievebench::jobs {

void ChartTable::add_row(std::vector<std::string> cells) {
  if (cells.size() != columns.size()) {
    throw std::invalid_argument("chart table: row of " + std::to_string(cells.size()) + " cells for " +
                                std::to_string(columns.size()) + " columns");
  }
  for (std::string& cell : cells) {
    for (char& ch : cell) {
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = ' ';
    }
  }
  rows.push_back(std::move(cells));
}

std::size_t ChartTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  throw std::out_of_range("chart table: no column '" + std::string(name) + "'");
}

std::string csv_number(double v) { return std::isfinite(v) ? number_text(v) : std::string(); }

std::string to_csv(const ChartTable& table) {
  std::string out = csv_record(table.columns);
  for (const auto& r : table.rows) out += csv_record(r);
  return out;
}

}  // namespace sievebench::jobs
