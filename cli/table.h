// Tabular output of the DB commands in the three --format choices: aligned text (table), RFC 4180
// CSV, or a JSON array of objects (column name -> value; NULL -> null).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>

namespace sievebench::cli {

enum class Format { table, csv, json };

using Cell = std::variant<std::monostate, std::int64_t, double, std::string>;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};

// Adds `--format table|csv|json` (default table).
void add_format_option(CLI::App& app, Format& format);

// Adds `--db PATH` (default ./sievebench.db).
void add_db_option(CLI::App& app, std::string& db_path);

// Doubles are written with up to 10 significant digits in the table format and round-trip exact
// (17 digits) in csv and json. In the table format (for people) every control character of a
// header or cell is escaped (display_text), so names cannot move the cursor or forge lines.
void print_table(const Table& table, Format format, std::ostream& out);

// The same output row by row: csv and json write each row as it arrives; the table format holds
// the first `buffer_rows` rows to size the columns, then writes each row as it arrives (a later,
// longer cell widens its column for that row only). finish() (or the destructor) ends the output.
class TableWriter {
 public:
  TableWriter(std::vector<std::string> columns, Format format, std::ostream& out,
              std::size_t buffer_rows = static_cast<std::size_t>(-1));
  TableWriter(const TableWriter&) = delete;
  TableWriter& operator=(const TableWriter&) = delete;
  ~TableWriter();
  void row(const std::vector<Cell>& cells);
  void finish();

 private:
  void flush_buffer();
  void line(const std::vector<std::string>& cells);

  std::vector<std::string> columns_;
  Format format_;
  std::ostream& out_;
  std::size_t buffer_rows_;
  std::vector<std::size_t> width_;
  std::vector<std::vector<std::string>> buffer_;
  bool streaming_ = false, any_row_ = false, finished_ = false;
};

// Text for a terminal: C0 controls, DEL and the C1 controls (U+0080..U+009F) as escapes
// (\n, \t, \r, \xHH, \u00HH); everything else unchanged.
std::string display_text(const std::string& s);

std::string cell_text(const Cell& cell, bool exact = false);

}  // namespace sievebench::cli
