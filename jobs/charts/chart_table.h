// The data table of a chart: what is plotted, written beside the image as CSV (jobs/io/csv.h: RFC 4180
// quoting, header row, "\n" line ends). Every column name carries its unit suffix (t_s, cost_cpu_s; no suffix for
// dimensionless fractions and ranks). Cells are text; an empty cell is a missing value (NaN), which
// gnuplot skips and pandas reads as NaN.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace sievebench::jobs {

struct ChartTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // one cell per column

  // Appends a row; std::invalid_argument unless it has one cell per column. Control characters in a
  // cell (line ends, CR, TAB, ...) become spaces: gnuplot reads the CSV line by line and loses its
  // column headers at a CR, so every cell is one line of text.
  void add_row(std::vector<std::string> cells);
  // Index of the column `name`; std::out_of_range naming it when absent.
  std::size_t column(std::string_view name) const;
};

// Shortest text that reads back to the same double; "" for NaN and infinities (missing).
std::string csv_number(double v);

std::string to_csv(const ChartTable& table);

}  // namespace sievebench::jobs
