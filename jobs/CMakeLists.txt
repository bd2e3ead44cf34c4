# jobs/: everything between the leaf modules (solver, fitting, db) and the command line, one
# library per concern. The layers, enforced by tests/architecture/check_includes.cmake:
#
#   io         files, JSON text, canonical hashing, problems, clocks, child processes (std, nlohmann, OpenSSL)
#   documents  scene and sweep documents, designs, LIGGGHTS export           -> io, solver, model registry
#   analysis   fit stage, ranking, studies, automatic resolution, prediction -> documents, fitting, db
#   charts     gnuplot charts of analysed results                           -> analysis
#   execution  queue service, workers, pools, Slurm backend (slurm/)         -> analysis
#
# charts and execution do not know each other. sievebench::jobs is all of it (for the CLI and tests).
find_package(OpenSSL REQUIRED)

add_library(sievebench_jobs_io STATIC
  io/atomic_file.cpp
  io/child_process.cpp
  io/canonical.cpp
  io/csv.cpp
  io/input_file.cpp
  io/json_reader.cpp
  io/json_text.cpp
  io/problem.cpp)
target_include_directories(sievebench_jobs_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sievebench_jobs_io
  PUBLIC sievebench::solver nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto sievebench_warnings)
sievebench_build_speed(sievebench_jobs_io <nlohmann/json.hpp> <Eigen/Dense> <filesystem>)

# Gauge scenes (documents/gauge_scene.h) embedded at configure time; re-run when a file changes.
set(GAUGE_SCENE_FILES g1.json g2.json g3.json G1_packing.csv)
set(GAUGE_FILE_ENTRIES "")
foreach(f IN LISTS GAUGE_SCENE_FILES)
  set(path ${CMAKE_CURRENT_SOURCE_DIR}/documents/gauge_scenes/${f})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  file(READ ${path} text)
  string(APPEND GAUGE_FILE_ENTRIES "    {\"${f}\", R\"sievebench_data(${text})sievebench_data\"},\n")
endforeach()
configure_file(documents/gauge_scene_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/gauge_scene_data.cpp @ONLY)

add_library(sievebench_jobs_documents STATIC
  documents/convert.cpp
  documents/design.cpp
  documents/example_scene.cpp
  documents/gauge_scene.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/gauge_scene_data.cpp
  documents/liggghts_export.cpp
  documents/packing_csv.cpp
  documents/scene_json.cpp
  documents/settle_group.cpp
  documents/sweep_spec.cpp)
target_link_libraries(sievebench_jobs_documents
  PUBLIC sievebench_jobs_io sievebench::solver sievebench::fitting sievebench::db
  PRIVATE sievebench_version sievebench_warnings)
sievebench_build_speed(sievebench_jobs_documents <nlohmann/json.hpp> <Eigen/Dense> <filesystem>)

add_library(sievebench_jobs_analysis STATIC
  analysis/auto_resolution.cpp
  analysis/fit_report.cpp
  analysis/fit_stage.cpp
  analysis/prediction.cpp
  analysis/ranking.cpp
  analysis/stored_fit.cpp
  analysis/study.cpp)
target_link_libraries(sievebench_jobs_analysis
  PUBLIC sievebench_jobs_documents sievebench::fitting sievebench::db
  PRIVATE sievebench_warnings)
sievebench_build_speed(sievebench_jobs_analysis <nlohmann/json.hpp> <Eigen/Dense> <filesystem> <ceres/ceres.h>)

add_library(sievebench_jobs_charts STATIC
  charts/chart.cpp
  charts/chart_cd.cpp
  charts/chart_output.cpp
  charts/chart_residual.cpp
  charts/chart_response.cpp
  charts/chart_study.cpp
  charts/chart_table.cpp
  charts/gnuplot.cpp
  charts/palette.cpp
  charts/report.cpp)
target_link_libraries(sievebench_jobs_charts
  PUBLIC sievebench_jobs_analysis
  PRIVATE sievebench_warnings)
sievebench_build_speed(sievebench_jobs_charts <nlohmann/json.hpp> <Eigen/Dense> <filesystem>)

add_library(sievebench_jobs_execution STATIC
  execution/attempt.cpp
  execution/fake_run.cpp
  execution/pool.cpp
  execution/service.cpp
  execution/shared_settle.cpp
  execution/submit.cpp
  execution/worker.cpp)
target_link_libraries(sievebench_jobs_execution
  PUBLIC sievebench_jobs_analysis
  PRIVATE sievebench_version sievebench_warnings)
sievebench_build_speed(sievebench_jobs_execution <nlohmann/json.hpp> <Eigen/Dense> <filesystem>)

add_library(sievebench_jobs INTERFACE)
add_library(sievebench::jobs ALIAS sievebench_jobs)
target_link_libraries(sievebench_jobs INTERFACE
  sievebench_jobs_io sievebench_jobs_documents sievebench_jobs_analysis sievebench_jobs_charts
  sievebench_jobs_execution)

add_subdirectory(execution/slurm)
