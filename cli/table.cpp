#include "cli/table.h"

#include <algorithm>
#include <iomanip>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace sievebench::cli {

void add_format_option(CLI::App& app, Format& format) {
  const std::map<std::string, Format> names{{"table", Format::table}, {"csv", Format::csv}, {"json", Format::json}};
  app.add_option("--format", format, "output format: table, csv or json")
      ->transform(CLI::CheckedTransformer(names, CLI::ignore_case))
      ->default_str("table");
}

void add_db_option(CLI::App& app, std::string& db_path) {
  app.add_option("--db", db_path, "SQLite database file")->default_str("./sievebench.db");
}

std::string cell_text(const Cell& cell, bool exact) {
  struct V {
    bool exact;
    std::string operator()(std::monostate) const { return {}; }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const {
      std::ostringstream o;
      o << std::setprecision(exact ? 17 : 10) << v;
      return o.str();
    }
    std::string operator()(const std::string& v) const { return v; }
  };
  return std::visit(V{exact}, cell);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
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

void print_table(const Table& t, Format format, std::ostream& out) {
  switch (format) {
    case Format::csv: {
      for (std::size_t i = 0; i < t.columns.size(); ++i) out << (i ? "," : "") << csv_field(t.columns[i]);
      out << "\n";
      for (const auto& row : t.rows) {
        for (std::size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << csv_field(cell_text(row[i], true));
        out << "\n";
      }
      return;
    }
    case Format::json: {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& row : t.rows) {
        nlohmann::json obj = nlohmann::json::object();
        for (std::size_t i = 0; i < row.size() && i < t.columns.size(); ++i) obj[t.columns[i]] = cell_json(row[i]);
        arr.push_back(std::move(obj));
      }
      out << arr.dump(2) << "\n";
      return;
    }
    case Format::table: {
      std::vector<std::size_t> width(t.columns.size());
      std::vector<std::vector<std::string>> text;
      for (std::size_t i = 0; i < t.columns.size(); ++i) width[i] = t.columns[i].size();
      for (const auto& row : t.rows) {
        std::vector<std::string> r;
        for (std::size_t i = 0; i < row.size(); ++i) {
          std::string s = cell_text(row[i]);
          std::replace(s.begin(), s.end(), '\n', ' ');
          if (i < width.size()) width[i] = std::max(width[i], s.size());
          r.push_back(std::move(s));
        }
        text.push_back(std::move(r));
      }
      auto line = [&](const std::vector<std::string>& cells) {
        for (std::size_t i = 0; i < cells.size(); ++i) {
          const bool last = i + 1 == cells.size();
          out << cells[i];
          if (!last) out << std::string(width[i] - std::min(width[i], cells[i].size()) + 2, ' ');
        }
        out << "\n";
      };
      line(t.columns);
      for (const auto& r : text) line(r);
      return;
    }
  }
}

}  // namespace sievebench::cli
