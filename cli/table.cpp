#include "cli/table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "jobs/io/csv.h"
#include "jobs/io/json_reader.h"

namespace sievebench::cli {

namespace {
// Terminal width the table format fits (0 = unlimited, `--wide`).
std::size_t g_table_width = kTableWidth;
}  // namespace

void add_format_option(CLI::App& app, Format& format) {
  add_choice_option<Format>(app, "--format", format,
                            {{"table", Format::table}, {"csv", Format::csv}, {"json", Format::json}},
                            "output format (default table)", "table");
  app.add_flag_callback(
      "--wide", [] { g_table_width = 0; },
      "table format: every column on one line however wide (default: wrap into blocks of at most " +
          std::to_string(kTableWidth) + " columns, each repeating the first column)");
}

void set_table_width(std::size_t width) { g_table_width = width; }

std::string people_number(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string exact_number(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  return jobs::number_text(v);
}

void add_db_option(CLI::App& app, std::string& db_path) {
  app.add_option("--db", db_path, "SQLite database file")->default_str("./sievebench.db");
}

std::string cell_text(const Cell& cell, bool exact) {
  struct V {
    bool exact;
    std::string operator()(std::monostate) const { return {}; }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const { return exact ? exact_number(v) : people_number(v); }
    std::string operator()(const std::string& v) const { return v; }
  };
  return std::visit(V{exact}, cell);
}

namespace {

nlohmann::json cell_json(const Cell& cell) {
  struct V {
    nlohmann::json operator()(std::monostate) const { return nullptr; }
    nlohmann::json operator()(std::int64_t v) const { return v; }
    nlohmann::json operator()(double v) const { return v; }
    nlohmann::json operator()(const std::string& v) const { return v; }
  };
  return std::visit(V{}, cell);
}

}  // namespace

std::string display_text(const std::string& s) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto ch = static_cast<unsigned char>(s[i]);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (ch < 0x20 || ch == 0x7f) {
      out += "\\x";
      out += hex[ch >> 4];
      out += hex[ch & 15];
    } else if (ch == 0xc2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) >= 0x80 &&
               static_cast<unsigned char>(s[i + 1]) <= 0x9f) {
      const auto c1 = static_cast<unsigned char>(s[++i]);  // UTF-8 of U+0080..U+009F (e.g. CSI U+009B)
      out += "\\u00";
      out += hex[c1 >> 4];
      out += hex[c1 & 15];
    } else {
      out += static_cast<char>(ch);
    }
  }
  return out;
}

TableWriter::TableWriter(std::vector<std::string> columns, Format format, std::ostream& out, std::size_t buffer_rows)
    : columns_(std::move(columns)), format_(format), out_(out), buffer_rows_(buffer_rows) {
  switch (format_) {
    case Format::csv:
      jobs::write_csv_record(out_, columns_);
      break;
    case Format::json: break;
    case Format::table:
      for (std::string& c : columns_) c = display_text(c);
      for (const std::string& c : columns_) width_.push_back(c.size());
      break;
  }
}

TableWriter::~TableWriter() {
  try {
    finish();
  } catch (...) {
    // A stream error at destruction has nowhere to go.
  }
}

void TableWriter::line(const std::vector<std::string>& cells) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    out_ << cells[i];
    if (i + 1 < cells.size()) {
      const std::size_t w = i < width_.size() ? width_[i] : 0;
      out_ << std::string(w - std::min(w, cells[i].size()) + 2, ' ');
    }
  }
  out_ << "\n";
}

void TableWriter::flush_buffer() {
  // Wrapped into column blocks when the whole table is buffered (finish before buffer_rows rows) and
  // wider than the width: block b shows column 0 and the next columns that fit.
  std::size_t total = 0;
  for (std::size_t w : width_) total += w + 2;
  if (finished_ && g_table_width > 0 && total > g_table_width + 2 && columns_.size() > 2) {
    std::size_t next = 1;
    bool first = true;
    while (next < columns_.size()) {
      std::vector<std::size_t> cols{0};
      std::size_t used = width_[0];
      while (next < columns_.size() && (cols.size() == 1 || used + 2 + width_[next] <= g_table_width)) {
        used += 2 + width_[next];
        cols.push_back(next++);
      }
      if (!first) out_ << "\n";
      first = false;
      const auto pick = [&](const std::vector<std::string>& r) {
        std::vector<std::string> out;
        for (std::size_t c : cols) out.push_back(c < r.size() ? r[c] : std::string());
        return out;
      };
      const std::vector<std::size_t> all_width = width_;
      std::vector<std::size_t> w;
      for (std::size_t c : cols) w.push_back(all_width[c]);
      width_ = w;
      line(pick(columns_));
      for (const auto& r : buffer_) line(pick(r));
      width_ = all_width;
    }
    buffer_.clear();
    buffer_.shrink_to_fit();
    streaming_ = true;
    return;
  }
  line(columns_);
  for (const auto& r : buffer_) line(r);
  buffer_.clear();
  buffer_.shrink_to_fit();
  streaming_ = true;
}

void TableWriter::row(const std::vector<Cell>& cells) {
  switch (format_) {
    case Format::csv: {
      std::vector<std::string> fields;
      for (const Cell& c : cells) fields.push_back(cell_text(c, true));
      jobs::write_csv_record(out_, fields);
      break;
    }
    case Format::json: {
      // Byte for byte what nlohmann::json::array().dump(2) writes for the whole array.
      nlohmann::json obj = nlohmann::json::object();
      for (std::size_t i = 0; i < cells.size() && i < columns_.size(); ++i) obj[columns_[i]] = cell_json(cells[i]);
      const std::string text = obj.dump(2);
      out_ << (any_row_ ? ",\n  " : "[\n  ");
      for (char ch : text) {
        out_ << ch;
        if (ch == '\n') out_ << "  ";
      }
      break;
    }
    case Format::table: {
      std::vector<std::string> r;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        std::string s = display_text(cell_text(cells[i]));
        if (!streaming_ && i < width_.size()) width_[i] = std::max(width_[i], s.size());
        r.push_back(std::move(s));
      }
      if (streaming_) {
        line(r);
      } else {
        buffer_.push_back(std::move(r));
        if (buffer_.size() >= buffer_rows_) flush_buffer();
      }
      break;
    }
  }
  any_row_ = true;
}

void TableWriter::finish() {
  if (finished_) return;
  finished_ = true;  // before flush_buffer: the whole table is known, it may be wrapped
  switch (format_) {
    case Format::csv: break;
    case Format::json: out_ << (any_row_ ? "\n]\n" : "[]\n"); break;
    case Format::table:
      if (!streaming_) flush_buffer();
      break;
  }
  out_.flush();
}

void print_table(const Table& t, Format format, std::ostream& out) {
  TableWriter w(t.columns, format, out);
  for (const auto& row : t.rows) w.row(row);
  w.finish();
}

}  // namespace sievebench::cli
