# Placeholder: the module's owner replaces this with its explicit source list.
add_library(sievebench_solver INTERFACE)
add_library(sievebench::solver ALIAS sievebench_solver)
target_include_directories(sievebench_solver INTERFACE ${PROJECT_SOURCE_DIR})
