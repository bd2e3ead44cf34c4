# Placeholder: the module's owner replaces this with its explicit source list.
add_library(sievebench_fitting INTERFACE)
add_library(sievebench::fitting ALIAS sievebench_fitting)
target_include_directories(sievebench_fitting INTERFACE ${PROJECT_SOURCE_DIR})
