add_executable(sievebench
  main.cpp
  commands.cpp
  progress.cpp
  run_output.cpp
  vtk_output.cpp
  scene_file.cpp
  cmd_scene.cpp
  cmd_simulate.cpp
  cmd_init.cpp
  cmd_submit.cpp
  cmd_work.cpp
  cmd_worker.cpp
  cmd_run_task.cpp
  cmd_status.cpp
  cmd_check.cpp
  cmd_show.cpp
  cmd_query.cpp
  cmd_export.cpp
  cmd_export_liggghts.cpp
  cmd_contact.cpp
  cmd_rerun.cpp
  cmd_cancel.cpp
  cmd_demo.cpp
  cmd_fit.cpp
  cmd_fit_csv.cpp
  cmd_rank.cpp
  cmd_study.cpp
  batch_csv.cpp
  ranking_output.cpp
  cmd_bench.cpp
  cmd_chart.cpp
  cmd_report.cpp
  cmd_predict.cpp
  stop_signals.cpp
  status_output.cpp
  submit_output.cpp
  table.cpp
  work_runner.cpp)
target_include_directories(sievebench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(sievebench PRIVATE sievebench::jobs sievebench::slurm CLI11::CLI11 nlohmann_json::nlohmann_json
                      sievebench_version sievebench_warnings)
sievebench_build_speed(sievebench <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Dense> <filesystem>)
