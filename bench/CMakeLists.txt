# G1 packing embedded at configure time (re-run when the CSV changes).
set(G1_PACKING_CSV_FILE ${CMAKE_CURRENT_SOURCE_DIR}/data/G1_packing.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${G1_PACKING_CSV_FILE})
file(READ ${G1_PACKING_CSV_FILE} G1_PACKING_CSV)
configure_file(g1_packing_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/g1_packing_data.cpp @ONLY)

add_library(sievebench_bench_scenes STATIC
  g1_scene.cpp
  g2_scene.cpp
  gauge.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/g1_packing_data.cpp
)
target_include_directories(sievebench_bench_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sievebench_bench_scenes PUBLIC sievebench::solver PRIVATE sievebench_jobs_documents sievebench_warnings)

add_executable(g1_bench g1_bench.cpp)
target_link_libraries(g1_bench PRIVATE sievebench_bench_scenes sievebench_warnings)
add_subdirectory(service)
add_subdirectory(integrators)
add_subdirectory(clumps)
add_subdirectory(ranking)

add_executable(g2_bench g2_bench.cpp)
target_link_libraries(g2_bench PRIVATE sievebench_bench_scenes sievebench_warnings)
