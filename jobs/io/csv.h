// CSV text (RFC 4180): the one reader and the one writer of every CSV the program reads or writes
// (packing CSV, fit-csv curves, pareto --csv, chart data, export, --format csv tables, simulate --out).
//
// Writer: a field is written as is unless it holds a comma, a double quote, CR or LF; then it is
// enclosed in double quotes and every quote inside is doubled (RFC 4180 §2.6, §2.7). Records end with
// "\n" (RFC 4180 asks for CRLF; every reader we know, pandas, gnuplot and spreadsheets included,
// accepts LF, and our outputs have always used it).
//
// Reader: records of fields separated by commas; a field may be quoted (`"a,b"`, `"say ""hi"""`,
// line ends inside quotes belong to the field); LF or CRLF line ends, a final line end optional; a
// UTF-8 byte-order mark at the start is skipped; blank lines are skipped. Malformed text (an
// unterminated quote, text after a closing quote) throws CsvError naming the source and the line;
// no error message ever quotes the text (the file may be any file the user named, not ours).
#pragma once

#include <istream>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sievebench::jobs {

// A double as a field: the shortest decimal text that reads back to the same bits (std::to_chars,
// e.g. 0.025, 1e-07, 2500); "nan", "inf", "-inf" as std::to_chars spells them.
std::string round_trip_text(double v);

// One field, quoted when needed (see above).
std::string csv_field(std::string_view text);

// The fields quoted as needed, joined by commas, ended by "\n".
std::string csv_record(const std::vector<std::string>& fields);
void write_csv_record(std::ostream& out, const std::vector<std::string>& fields);

// Malformed CSV: what() is "<source>:<line>: <problem>" or, with a column, "<source>:<line>:<column>:
// <problem>" (line 1-based; column as the caller numbers it). Never contains the file's text.
class CsvError : public std::runtime_error {
 public:
  CsvError(const std::string& source, int line, const std::string& problem);
  CsvError(const std::string& source, int line, int column, const std::string& problem);
  int line() const { return line_; }
  std::optional<int> column() const { return column_; }

 private:
  int line_;
  std::optional<int> column_;
};

struct CsvRecord {
  int line = 0;                      // 1-based line of the text where the record starts
  std::vector<std::string> fields;   // unquoted
};

struct CsvReadOptions {
  // Remove spaces, tabs and stray CRs around each field (outside its quotes); a line of only
  // whitespace is then blank.
  bool trim = false;
  // Skip lines whose first non-blank character is '#' (only at the start of a record).
  bool comments = false;
};

std::vector<CsvRecord> read_csv(std::string_view text, const std::string& source, const CsvReadOptions& options = {});
std::vector<CsvRecord> read_csv(std::istream& in, const std::string& source, const CsvReadOptions& options = {});

}  // namespace sievebench::jobs
