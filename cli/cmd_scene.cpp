// `sievebench scene --example`: print the built-in example scene (a small bed that runs in seconds);
// `sievebench scene --check FILE`: validate a scene file and print its fully defaulted form, with the
// sanity warnings (solver::sanity_warnings) on stderr;
// `sievebench scene --job N [--db F]`: print the scene a stored job runs (its canonical scene JSON).
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/scene_file.h"
#include "cli/table.h"
#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {

Action setup_scene(CLI::App& app) {
  struct Options {
    bool example = false;
    std::string check, db = "./sievebench.db";
    std::int64_t job = 0;
  };
  auto o = std::make_shared<Options>();
  auto* example = app.add_flag("--example", o->example, "print the built-in example scene JSON");
  auto* check = app.add_option("--check", o->check,
                               "validate a scene file and print it with every default filled in (warnings on stderr)")
                    ->check(CLI::ExistingFile);
  auto* job = app.add_option("--job", o->job, "print the scene of this stored job (its canonical scene JSON)")
                  ->check(CLI::PositiveNumber);
  add_db_option(app, o->db);
  example->excludes(check);
  job->excludes(example)->excludes(check);
  app.callback([&app, o, job] {
    if (!o->example && o->check.empty() && job->count() == 0) throw CLI::RequiredError("--example, --check or --job");
  });
  return [o]() {
    if (o->example) {
      std::cout << jobs::example_scene_json().dump(2) << "\n";
      return kExitOk;
    }
    if (o->job > 0) {
      jobs::Service s = jobs::Service::open(o->db, jobs::DbAccess::read_only);
      const auto d = s.job(db::JobId{o->job});
      if (!d) throw std::runtime_error("no job " + std::to_string(o->job) + " in " + o->db);
      std::cout << nlohmann::json::parse(d->job.params_json).dump(2) << "\n";
      return kExitOk;
    }
    const solver::Scene scene = load_scene_file(o->check);
    print_scene_warnings(scene, o->check, std::cerr);
    std::cout << jobs::scene_to_json(scene).dump(2) << "\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
