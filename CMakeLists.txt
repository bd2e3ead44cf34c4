cmake_minimum_required(VERSION 3.20)
project(sievebench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo defaults to -O2; the contact loop wants -O3 (same debug info).
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG" CACHE STRING "" FORCE)
# Release (what ./bootstrap.sh main builds): the same -O3 code without debug information, which
# halves the compile time (GCC's code generation does not depend on -g).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SIEVEBENCH_BUILD_TESTS "Build the test suite" ON)
option(SIEVEBENCH_WERROR "Treat warnings as errors" OFF)
option(SIEVEBENCH_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
# Precompiled third-party headers per library target (./bootstrap.sh turns them on). nlohmann/json,
# CLI11, Eigen and Ceres each cost a translation unit 1-3 s of parsing; a target parses them once.
# Off by default: ccache caches such builds only with extra sloppiness settings.
option(SIEVEBENCH_PCH "Precompile the heavy third-party headers of each library and of the binary" OFF)
option(SIEVEBENCH_UNITY "Compile each library and the binary as unity translation units of up to 8 sources" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Warnings for our own targets only (INTERFACE target, linked PRIVATE).
add_library(sievebench_warnings INTERFACE)
target_compile_options(sievebench_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  $<$<BOOL:${SIEVEBENCH_WERROR}>:-Werror>)
if(SIEVEBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# sievebench_build_speed(TARGET [NO_UNITY] HEADER...): how a library or the binary is compiled by the set-up
# (bootstrap.sh turns SIEVEBENCH_UNITY on; a plain configure keeps one translation unit per source,
# which rebuilds least after an edit and catches a source that lacks an include).
# - SIEVEBENCH_PCH: HEADER... (third-party) and a few standard headers precompiled for the target. Only
#   headers that no source of the target configures by macros beforehand (none of ours does). On top
#   of unity translation units they cost more than they save.
# - SIEVEBENCH_UNITY: up to 8 sources of the target compiled as one translation unit. Every source of
#   the binary generates the same inline code of CLI11 and nlohmann/json (a 40-line command took 9 s
#   at -O3, 7 s even at -O0); a batch generates it once, which halves the full build (BENCHMARKS.md,
#   "Fresh machine"). Names with internal linkage must therefore be unique within a target: a helper
#   two sources need belongs in a header, not in two anonymous namespaces.
# - NO_UNITY: the target keeps one translation unit per source even with SIEVEBENCH_UNITY. The solver
#   and the fitting use it: their speed depends on GCC's per-unit inlining decisions, which were
#   profiled per source (docs/threading.md), and G1's settle stage ran 9 % slower from a unity solver.
function(sievebench_build_speed target)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "NO_UNITY" "" "")
  if(SIEVEBENCH_PCH)
    target_precompile_headers(${target} PRIVATE <algorithm> <cmath> <map> <optional> <string> <variant>
                              <vector> ${ARG_UNPARSED_ARGUMENTS})
  endif()
  if(SIEVEBENCH_UNITY AND NOT ARG_NO_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
endfunction()

# Git hash stamped into version.h (never date or user): run rows record it.
include(cmake/version.cmake)

add_subdirectory(solver)
add_subdirectory(fitting)
add_subdirectory(db)
add_subdirectory(jobs)
add_subdirectory(bench)
add_subdirectory(cli)

if(SIEVEBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
