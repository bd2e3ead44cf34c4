# Placeholder: the module's owner replaces this with its explicit source list.
add_library(sievebench_db INTERFACE)
add_library(sievebench::db ALIAS sievebench_db)
target_include_directories(sievebench_db INTERFACE ${PROJECT_SOURCE_DIR})
