// `sievebench rank [--db] [--sweep S] [--by PARAM] [--scope all|undersize|classes] [--format]`:
// every model against every fitted curve of every run (one comparison = one run and scope), then
// the same per value of each swept parameter (or of PARAM only): which model wins where.
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/ranking_output.h"
#include "cli/table.h"
#include "jobs/ranking.h"

namespace sievebench::cli {

Action setup_rank(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep;
    jobs::RankingOptions ranking;
    Format format = Format::table;
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_option("--sweep", o->sweep, "sweep name or id (default: every sweep)");
  app.add_option("--by", o->ranking.by,
                 "break down by this swept parameter only: axis JSON Pointer or its last token (default: every axis)");
  const std::map<std::string, jobs::RankScope> scopes{
      {"all", jobs::RankScope::all}, {"undersize", jobs::RankScope::undersize}, {"classes", jobs::RankScope::classes}};
  app.add_option("--scope", o->ranking.scope,
                 "curves compared: all (each class and the whole undersize), undersize, classes")
      ->transform(CLI::CheckedTransformer(scopes, CLI::ignore_case))
      ->default_str("all");
  add_format_option(app, o->format);
  return [o]() {
    const jobs::Ranking r = jobs::rank_database(o->db, o->sweep, o->ranking);
    if (r.n_comparisons == 0) {
      throw std::runtime_error("no fits to rank in " + o->db + (o->sweep.empty() ? "" : " for sweep " + o->sweep) +
                               " (run `sievebench fit` first)");
    }
    if (o->format == Format::table) {
      std::cout << "ranking " << r.n_runs << " runs, " << r.n_comparisons
                << " comparisons (run x curve); rank by AICc within each, failures rank worst\n\n";
    }
    std::vector<std::pair<std::string, Table>> sections{{"models", model_summary_table(r.models)}};
    if (!r.by_parameter.empty()) sections.emplace_back("by_parameter", breakdown_table(r));
    print_sections(sections, o->format, std::cout);
    return kExitOk;
  };
}

}  // namespace sievebench::cli
