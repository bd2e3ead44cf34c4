// The data table of a chart: what is plotted, written beside the image as CSV (RFC 4180, header row,
// "\n" line ends). Every column name carries its unit suffix (t_s, cost_cpu_s; no suffix for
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

// One CSV field: quoted (with doubled quotes) when it holds a comma, quote, CR or LF.
std::string csv_quote(std::string_view field);

std::string to_csv(const ChartTable& table);

// RFC 4180 records of `text` (quoted fields, doubled quotes, CRLF or LF line ends; a final line end
// is optional; blank lines are skipped). std::invalid_argument with the line number for an
// unterminated quote or text after a closing quote.
std::vector<std::vector<std::string>> parse_csv(std::string_view text);

}  // namespace sievebench::jobs
