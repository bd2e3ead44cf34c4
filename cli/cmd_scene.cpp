// `sievebench scene --example`: print the built-in example scene (a small bed that runs in seconds);
// `sievebench scene --check FILE`: validate a scene file and print its fully defaulted form.
#include <iostream>
#include <memory>
#include <string>

#include "cli/command.h"
#include "cli/scene_file.h"
#include "jobs/documents/example_scene.h"
#include "jobs/documents/scene_json.h"

namespace sievebench::cli {

Action setup_scene(CLI::App& app) {
  struct Options {
    bool example = false;
    std::string check;
  };
  auto o = std::make_shared<Options>();
  auto* example = app.add_flag("--example", o->example, "print the built-in example scene JSON");
  auto* check = app.add_option("--check", o->check,
                               "validate a scene file and print it with every default filled in")
                    ->check(CLI::ExistingFile);
  example->excludes(check);
  app.callback([&app, o] {
    if (!o->example && o->check.empty()) throw CLI::RequiredError("--example or --check");
  });
  return [o]() {
    if (o->example) {
      std::cout << jobs::example_scene_json().dump(2) << "\n";
      return kExitOk;
    }
    std::cout << jobs::scene_to_json(load_scene_file(o->check)).dump(2) << "\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
