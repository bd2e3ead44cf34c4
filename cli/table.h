// Tabular output of the DB commands in the three --format choices: aligned text (table), RFC 4180
// CSV, or a JSON array of objects (column name -> value; NULL -> null).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>

#include "jobs/io/clock.h"

namespace sievebench::cli {

enum class Format { table, csv, json };

using Cell = std::variant<std::monostate, std::int64_t, double, std::string>;

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};

// Width the table format fits by default (characters).
inline constexpr std::size_t kTableWidth = 120;

// Adds an option `name` taking one of the `choices` names (case-insensitive), default `default_name`.
// --help shows `name a|b|c=default`, not CLI11's transformer text `ENUM:value in {a->0,...} OR {0,...}`.
template <typename T>
CLI::Option* add_choice_option(CLI::App& app, const std::string& name, T& value,
                               const std::vector<std::pair<std::string, T>>& choices, const std::string& description,
                               const std::string& default_name) {
  std::string names;
  for (const auto& c : choices) names += (names.empty() ? "" : "|") + c.first;
  return app.add_option(name, value, description)
      ->transform(CLI::CheckedTransformer(choices, CLI::ignore_case).description(""))
      ->type_name(names)
      ->default_str(default_name);
}

// Adds `--format table|csv|json` (default table) and `--wide` (table format: no wrapping).
void add_format_option(CLI::App& app, Format& format);

// Width the table format wraps at; 0 = never (what --wide sets). For tests.
void set_table_width(std::size_t width);

// A number for people: at most 4 significant digits (printf %.4g: 1.806, 6.371e-31, 1.5e+06).
std::string people_number(double v);
// A number for machines: the shortest text that reads back to the same double (0.025, not
// 0.025000000000000001; integral values without a decimal point); nan, inf, -inf as such.
std::string exact_number(double v);

// Adds `--db PATH` (default ./sievebench.db).
void add_db_option(CLI::App& app, std::string& db_path);

// Doubles are written as people_number in the table format and as exact_number in csv (json:
// nlohmann's shortest round-trip form). A table wider than the width (kTableWidth unless --wide) is
// wrapped into blocks of columns, each repeating the first column, when it is printed whole. In the table format (for people) every control character of a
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

using jobs::iso_utc;  // ISO 8601 UTC times (jobs/io/clock.h)

}  // namespace sievebench::cli
