# sievebench::slurm: the Slurm cluster backend (jobs::Backend implementation, `run-task`, command
# lines, output parsers, process runner, task manifests, result files). Builds on sievebench::jobs
# (queue service, scene JSON, case hashing incl. jobs::sha256_hex); jobs does not link this library.
# No SQL here: the queue lives in db/.
add_library(sievebench_slurm STATIC
  case_file_names.cpp
  failure_class.cpp
  jobcomp_parse.cpp
  manifest.cpp
  result_file.cpp
  run_result_json.cpp
  run_task.cpp
  sacct_parse.cpp
  slurm_backend.cpp
  slurm_client.cpp
  slurm_commands.cpp
  slurm_jobs_view.cpp
  slurm_work.cpp
  squeue_parse.cpp
  task_record.cpp
  text_fields.cpp)
add_library(sievebench::slurm ALIAS sievebench_slurm)
target_include_directories(sievebench_slurm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sievebench_slurm
  PUBLIC sievebench_jobs_execution sievebench::solver nlohmann_json::nlohmann_json
  PRIVATE sievebench_version sievebench_warnings)
sievebench_build_speed(sievebench_slurm <nlohmann/json.hpp> <Eigen/Dense> <filesystem>)
