# Module rules (README "Module map"): fails if a source includes what its module may not use.
#   solver  : Eigen + std only
#   fitting : Ceres + Eigen only
#   db      : SQLite only (the only module with SQL)
#   jobs    : solver, fitting, db, nlohmann-json (no sqlite3.h)
#   jobs/io        : no other jobs layer, no db, no fitting
#   jobs/documents : io (+ solver, db records, the model registry); not analysis, charts, execution
#   jobs/analysis  : documents, io (+ fitting, db); not charts, execution
#   jobs/charts    : analysis and below; not execution
#   jobs/execution : analysis and below (slurm/ inside); not charts
#   cli     : jobs, db/records.h, CLI11, nlohmann-json (no sqlite3.h, no Ceres, no bench/, no solver internals beyond jobs)
set(rules
  "solver|sqlite3\\.h|nlohmann/|ceres/|\"fitting/|\"db/|\"jobs/|\"cli/"
  "fitting|sqlite3\\.h|nlohmann/|\"solver/|\"db/|\"jobs/|\"cli/"
  "db|Eigen/|nlohmann/|ceres/|\"solver/|\"fitting/|\"jobs/|\"cli/"
  "jobs|sqlite3\\.h|\"cli/|\"bench/"
  "jobs/io|\"jobs/documents/|\"jobs/analysis/|\"jobs/charts/|\"jobs/execution/|\"db/|\"fitting/"
  "jobs/documents|\"jobs/analysis/|\"jobs/charts/|\"jobs/execution/"
  "jobs/analysis|\"jobs/charts/|\"jobs/execution/"
  "jobs/charts|\"jobs/execution/"
  "jobs/execution|\"jobs/charts/"
  "cli|sqlite3\\.h|ceres/|\"db/sqlite\\.h|\"bench/")
set(failures "")
foreach(rule ${rules})
  string(REPLACE "|" ";" parts "${rule}")
  list(GET parts 0 module)
  list(REMOVE_AT parts 0)
  file(GLOB_RECURSE files ${ROOT}/${module}/*.h ${ROOT}/${module}/*.cpp)
  foreach(f ${files})
    file(STRINGS ${f} includes REGEX "^[ \t]*#[ \t]*include")
    foreach(inc ${includes})
      foreach(forbidden ${parts})
        if(inc MATCHES "${forbidden}")
          string(APPEND failures "\n  ${f}: '${inc}' is not allowed in module ${module}")
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()
if(failures)
  message(FATAL_ERROR "Include rules violated:${failures}")
endif()
message(STATUS "include rules ok")
