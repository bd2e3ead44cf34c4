// `sievebench init [--db PATH]`: create the database (or migrate an older one); idempotent.
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {

Action setup_init(CLI::App& app) {
  auto db = std::make_shared<std::string>("./sievebench.db");
  add_db_option(app, *db);
  return [db]() {
    jobs::Service s = jobs::Service::open(*db, jobs::DbAccess::create);
    std::cout << "database " << *db << " ready (schema version " << s.schema_version() << ", "
              << s.sweeps().size() << " sweeps)\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
