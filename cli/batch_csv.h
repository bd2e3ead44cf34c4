// A measured batch-sieving curve as CSV (`sievebench fit-csv`):
//   t_s,<class 1>,<class 2>,...        header: first column t_s (seconds), then one column per class
//   0,0.020,0.030                      amount of the class still on the screen at t_s: mass (any one
//   0.5,0.012,0.027                    unit, e.g. kg) or fraction of its initial amount
// Blank lines and lines starting with '#' are skipped; fields may be quoted ("fines", RFC 4180, read
// with jobs/io/csv.h); a UTF-8 BOM and CRLF line ends are accepted. Values must be finite numbers,
// t_s >= 0 and amounts >= 0. Columns named as sigma columns (`fit-csv --sigma-column`) are not
// classes: they hold the 1-sigma measurement uncertainty of a class column, in its unit, finite and > 0.
#pragma once

#include <istream>
#include <string>
#include <vector>

namespace sievebench::cli {

struct BatchCsv {
  std::vector<double> t_s;
  std::vector<std::string> class_names;          // header names of the amount columns
  std::vector<std::vector<double>> remaining;    // remaining[class][row]
  std::vector<std::string> sigma_names;          // the sigma columns asked for, in the order asked
  std::vector<std::vector<double>> sigma;        // sigma[k][row] for sigma_names[k]
};

// Malformed input: jobs::CsvError, what() is "<source>:<line>:<column>: <what was expected>"
// (1-based; column = field index, 0 when the whole line is at fault; a quoting error names only the
// line). It never quotes the file's text: the file may be any file the user named.
// sigma_columns: header names read as sigma columns; a name missing from the header is an error
// "<source>:<header line>:0: no column '<name>' (--sigma-column)".
BatchCsv read_batch_csv(std::istream& in, const std::string& source_name,
                        const std::vector<std::string>& sigma_columns = {});

}  // namespace sievebench::cli
