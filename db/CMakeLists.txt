add_library(sievebench_db STATIC
  sqlite.cpp
  migrations.cpp
  ownership.cpp
  sweep_store.cpp
  settle_store.cpp
  job_queue.cpp
  job_listing.cpp
  result_store.cpp
  fit_store.cpp
  report_queries.cpp
  study_queries.cpp
  backend_store.cpp)
add_library(sievebench::db ALIAS sievebench_db)
target_include_directories(sievebench_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sievebench_db PUBLIC SQLite::SQLite3 PRIVATE sievebench_warnings)
sievebench_build_speed(sievebench_db <sqlite3.h>)
