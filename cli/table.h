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
// (17 digits) in csv and json.
void print_table(const Table& table, Format format, std::ostream& out);

std::string cell_text(const Cell& cell, bool exact = false);

// One CSV field (RFC 4180): quoted, with doubled quotes, when it holds a comma, quote or newline.
std::string csv_field(const std::string& s);

}  // namespace sievebench::cli
