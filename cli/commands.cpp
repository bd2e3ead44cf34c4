#include "cli/command.h"

namespace sievebench::cli {

Action setup_scene(CLI::App&);
Action setup_simulate(CLI::App&);
Action setup_init(CLI::App&);
Action setup_submit(CLI::App&);
Action setup_work(CLI::App&);
Action setup_worker(CLI::App&);
Action setup_run_task(CLI::App&);
Action setup_status(CLI::App&);
Action setup_show(CLI::App&);
Action setup_query(CLI::App&);
Action setup_export(CLI::App&);
Action setup_export_liggghts(CLI::App&);
Action setup_rerun(CLI::App&);
Action setup_cancel(CLI::App&);
Action setup_demo(CLI::App&);
Action setup_fit(CLI::App&);
Action setup_rank(CLI::App&);
Action setup_study(CLI::App&);
Action setup_fit_csv(CLI::App&);
Action setup_bench(CLI::App&);
Action setup_chart(CLI::App&);
Action setup_check(CLI::App&);
Action setup_predict(CLI::App&);
Action setup_report(CLI::App&);
Action setup_contact(CLI::App&);

// The one table of subcommands (name, one-line summary, option set-up).
const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
      {"scene", "print the built-in example scene or check a scene file", &setup_scene},
      {"simulate", "run one scene (no database) and print its residual curve", &setup_simulate},
      {"demo", "run the built-in demo sweep end to end into ./sievebench.db", &setup_demo},
      {"init", "create or migrate the database", &setup_init},
      {"submit", "validate a sweep file and queue its jobs", &setup_submit},
      {"work", "run the queued jobs (N local worker processes, or Slurm) until the queue is drained", &setup_work},
      {"worker", "internal: one worker process (started by `work`)", &setup_worker},
      {"run-task", "internal: one Slurm array task (started by `work --backend slurm`)", &setup_run_task},
      {"status", "job counts per state, running and failed jobs", &setup_status},
      {"check", "check the database for damage (integrity_check, foreign_key_check); read-only", &setup_check},
      {"show", "one job: state, attempt history, run summary", &setup_show},
      {"query", "jobs with swept parameters and results; --sql for read-only SQL", &setup_query},
      {"export", "residual histories as CSV", &setup_export},
      {"contact", "one binary collision with a scene's material and step: restitution, contact time, overlap", &setup_contact},
      {"export-liggghts", "write a scene as a LIGGGHTS input deck + STL meshes for cross-checks", &setup_export_liggghts},
      {"rerun", "re-queue failed (or other finished) jobs with new attempts", &setup_rerun},
      {"cancel", "cancel queued and running jobs", &setup_cancel},
      {"fit", "fit the screening models to stored runs that lack fits (--refit: all)", &setup_fit},
      {"rank", "rank the models over the fitted runs, overall and per swept parameter value", &setup_rank},
      {"study", "speed versus accuracy of every setting of a sweep against its reference (verdicts, Pareto front)", &setup_study},
      {"fit-csv", "fit and rank the models on a measured batch-sieving curve (CSV, no DEM)", &setup_fit_csv},
      {"bench", "gauge-scene benchmark (g1, g2): timings and residual fractions", &setup_bench},
      {"predict", "residual curves at an untested operating point from surfaces over a sweep; --validate", &setup_predict},
      {"chart", "charts as PNG + SVG (gnuplot) with their data as CSV: residual, ranking, pareto, stability, response, predict", &setup_chart},
      {"report", "a self-contained HTML report of a sweep (or every sweep): status, benchmark, charts, runs", &setup_report},
  };
  return table;
}

}  // namespace sievebench::cli
