// `sievebench check [--db PATH]`: PRAGMA integrity_check and foreign_key_check of the database,
// opened read-only (nothing is written). Exit 0 when intact, 1 when damaged (the problems and how
// to recover are printed to stdout).
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {

Action setup_check(CLI::App& app) {
  auto db = std::make_shared<std::string>("./sievebench.db");
  add_db_option(app, *db);
  return [db]() {
    const jobs::DatabaseCheck r = jobs::Service::check(*db);
    if (r.ok()) {
      std::cout << "check: " << *db << " ok (integrity_check, foreign_key_check)\n";
      return kExitOk;
    }
    std::cout << "check: " << *db << " is damaged\n";
    if (!r.unreadable.empty()) std::cout << "  unreadable: " << display_text(r.unreadable) << "\n";
    for (const std::string& p : r.integrity) std::cout << "  integrity_check: " << display_text(p) << "\n";
    for (const std::string& p : r.foreign_keys) std::cout << "  foreign_key_check: " << display_text(p) << "\n";
    if (!r.advice.empty()) std::cout << r.advice << "\n";
    return kExitFailure;
  };
}

}  // namespace sievebench::cli
