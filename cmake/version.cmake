# Generates ${CMAKE_BINARY_DIR}/generated/sievebench/version.h with the git hash of the source tree
# (suffix "-dirty" when the work tree has uncommitted changes). Re-run at every build.
set(SIEVEBENCH_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(sievebench_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${SIEVEBENCH_GENERATED_DIR}/sievebench/version.h
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${SIEVEBENCH_GENERATED_DIR}/sievebench/version.h
  COMMENT "Stamping git hash")
add_library(sievebench_version INTERFACE)
target_include_directories(sievebench_version INTERFACE ${SIEVEBENCH_GENERATED_DIR})
add_dependencies(sievebench_version sievebench_version_header)
