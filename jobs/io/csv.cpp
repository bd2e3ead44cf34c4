#include "jobs/io/csv.h"

#include <charconv>
#include <iterator>

namespace sievebench::jobs {

std::string round_trip_text(double v) {
  char buffer[64];  // the longest shortest form of a double is 24 characters
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_record(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) out += ',';
    out += csv_field(fields[i]);
  }
  out += '\n';
  return out;
}

void write_csv_record(std::ostream& out, const std::vector<std::string>& fields) { out << csv_record(fields); }

CsvError::CsvError(const std::string& source, int line, const std::string& problem)
    : std::runtime_error(source + ":" + std::to_string(line) + ": " + problem), line_(line) {}

CsvError::CsvError(const std::string& source, int line, int column, const std::string& problem)
    : std::runtime_error(source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + problem),
      line_(line),
      column_(column) {}

namespace {

bool blank(char c) { return c == ' ' || c == '\t'; }

class Parser {
 public:
  Parser(std::string_view text, const std::string& source, const CsvReadOptions& options)
      : t_(text), source_(source), o_(options) {
    if (t_.substr(0, 3) == "\xEF\xBB\xBF") i_ = 3;
  }

  std::vector<CsvRecord> records() {
    std::vector<CsvRecord> out;
    while (i_ < t_.size()) {
      if (o_.comments && comment_line()) continue;
      CsvRecord r;
      r.line = line_;
      bool any_quoted = false;
      for (;;) {
        bool quoted = false;
        r.fields.push_back(field(quoted));
        any_quoted = any_quoted || quoted;
        if (i_ < t_.size() && t_[i_] == ',') {
          ++i_;
          continue;
        }
        end_of_line();
        break;
      }
      const bool is_blank = r.fields.size() == 1 && r.fields[0].empty() && !any_quoted;
      if (!is_blank) out.push_back(std::move(r));
    }
    return out;
  }

 private:
  // At the start of a record: skips a '#' line (and its line end).
  bool comment_line() {
    std::size_t k = i_;
    while (k < t_.size() && blank(t_[k])) ++k;
    if (k >= t_.size() || t_[k] != '#') return false;
    while (k < t_.size() && t_[k] != '\n' && t_[k] != '\r') ++k;
    i_ = k;
    end_of_line();
    return true;
  }

  // Consumes "\n", "\r\n" or "\r" (or nothing at the end of the text).
  void end_of_line() {
    if (i_ >= t_.size()) return;
    if (t_[i_] == '\r' && i_ + 1 < t_.size() && t_[i_ + 1] == '\n') ++i_;
    ++i_;
    ++line_;
  }

  bool at_field_end() const { return i_ >= t_.size() || t_[i_] == ',' || t_[i_] == '\n' || t_[i_] == '\r'; }

  void skip_blanks() {
    // A CR not followed by LF counts as a line end, so only spaces and tabs are skipped here.
    while (i_ < t_.size() && blank(t_[i_])) ++i_;
  }

  std::string field(bool& quoted) {
    if (o_.trim) skip_blanks();
    std::string out;
    if (i_ < t_.size() && t_[i_] == '"') {
      quoted = true;
      const int opened = line_;
      ++i_;
      for (;;) {
        if (i_ >= t_.size()) throw CsvError(source_, opened, "unterminated quoted field (opened on this line)");
        const char c = t_[i_++];
        if (c == '"') {
          if (i_ < t_.size() && t_[i_] == '"') {
            out += '"';
            ++i_;
            continue;
          }
          break;
        }
        if (c == '\n' || (c == '\r' && (i_ >= t_.size() || t_[i_] != '\n'))) ++line_;
        out += c;
      }
      if (o_.trim) skip_blanks();
      if (!at_field_end()) throw CsvError(source_, line_, "text after a closing quote");
      return out;
    }
    const std::size_t start = i_;
    while (!at_field_end()) ++i_;
    std::string_view v = t_.substr(start, i_ - start);
    if (o_.trim) {
      while (!v.empty() && blank(v.back())) v.remove_suffix(1);
    }
    return std::string(v);
  }

  std::string_view t_;
  const std::string& source_;
  const CsvReadOptions& o_;
  std::size_t i_ = 0;
  int line_ = 1;
};

}  // namespace

std::vector<CsvRecord> read_csv(std::string_view text, const std::string& source, const CsvReadOptions& options) {
  return Parser(text, source, options).records();
}

std::vector<CsvRecord> read_csv(std::istream& in, const std::string& source, const CsvReadOptions& options) {
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return read_csv(text, source, options);
}

}  // namespace sievebench::jobs
