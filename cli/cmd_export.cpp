// `sievebench export [--sweep S] [--out FILE]`: residual histories (one row per run, class and
// sample time) as CSV, to stdout (no --out, or `--out -`), a FIFO, or a file that appears complete or
// not at all (jobs/io/atomic_file.h: exclusive temporary file, renamed when complete; a directory or
// device as FILE is refused and leaves nothing behind).
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/table.h"
#include "jobs/io/atomic_file.h"
#include "jobs/io/csv.h"
#include "jobs/execution/service.h"

namespace sievebench::cli {

Action setup_export(CLI::App& app) {
  struct Options {
    std::string db = "./sievebench.db", sweep, out;
  };
  auto o = std::make_shared<Options>();
  add_db_option(app, o->db);
  app.add_option("--sweep", o->sweep, "sweep name or id (default: all)");
  app.add_option("--out", o->out, "CSV file, FIFO or - (default: stdout)");
  return [o]() {
    jobs::Service s = jobs::Service::open(o->db, jobs::DbAccess::read_only);
    std::optional<db::SweepId> sweep;
    if (!o->sweep.empty()) sweep = s.resolve_sweep(o->sweep).id;
    std::int64_t n = 0;
    const auto write_rows = [&](std::ostream& out) {
      out << std::setprecision(17);
      out << "run_id,job_id,sweep,case_key,seed,size_class,class_name,diameter_m,t_s,mass_kg,count,"
             "remaining_fraction,axes_json\n";
      s.for_each_residual_row(sweep, [&](const db::ResidualExportRow& r) {
        out << r.run_id.value << ',' << r.job_id.value << ',' << jobs::csv_field(r.sweep_name) << ',' << r.case_key << ','
            << r.seed << ',' << r.size_class << ',' << jobs::csv_field(r.class_name) << ',' << r.diameter_m << ',' << r.t_s
            << ',' << r.mass_kg << ',' << r.count << ',';
        if (r.remaining_fraction) out << *r.remaining_fraction;
        out << ',' << jobs::csv_field(r.axes_json) << '\n';
        ++n;
      });
    };
    jobs::write_file_atomic(o->out.empty() ? std::string("-") : o->out, write_rows, jobs::SpecialTargets::stream);
    if (!o->out.empty() && o->out != "-") std::cerr << "export: " << n << " rows written to " << o->out << "\n";
    return kExitOk;
  };
}

}  // namespace sievebench::cli
