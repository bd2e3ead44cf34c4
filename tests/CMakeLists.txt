# sievebench_add_test(<name> LABELS <label>... SOURCES <src>... [LIBS <target>...])
# One executable per test file, discovered by gtest; every test carries its ctest labels
# (unit, verification, regression, integration, slurm).
function(sievebench_add_test name)
  cmake_parse_arguments(T "" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} sievebench_test_support GTest::gtest GTest::gmock
                        GTest::gtest_main sievebench_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

add_library(sievebench_test_support INTERFACE)
target_include_directories(sievebench_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(sievebench_test_support INTERFACE
  SIEVEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SIEVEBENCH_BINARY_DIR="${PROJECT_BINARY_DIR}")

foreach(sub solver verification fitting db jobs cli integration regression)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

add_test(NAME architecture.include_rules
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_includes.cmake)
set_tests_properties(architecture.include_rules PROPERTIES LABELS unit)
