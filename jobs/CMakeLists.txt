# Placeholder: the module's owner replaces this with its explicit source list.
add_library(sievebench_jobs INTERFACE)
add_library(sievebench::jobs ALIAS sievebench_jobs)
target_include_directories(sievebench_jobs INTERFACE ${PROJECT_SOURCE_DIR})
