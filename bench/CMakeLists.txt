# The gauge scenes are data (jobs/documents/gauge_scene.h, embedded JSON); every benchmark reads
# them from there.
add_library(sievebench_bench_scenes INTERFACE)
target_link_libraries(sievebench_bench_scenes INTERFACE sievebench_jobs_documents)

add_executable(g1_bench g1_bench.cpp)
target_link_libraries(g1_bench PRIVATE sievebench_bench_scenes sievebench_warnings)
add_subdirectory(service)
add_subdirectory(integrators)
add_subdirectory(clumps)
add_subdirectory(ranking)

add_executable(g2_bench g2_bench.cpp)
target_link_libraries(g2_bench PRIVATE sievebench_bench_scenes sievebench_warnings)

add_executable(gauge_bench gauge_bench.cpp)
target_link_libraries(gauge_bench PRIVATE sievebench_bench_scenes sievebench_warnings)

add_executable(neighbor_bench neighbor_bench.cpp)
target_link_libraries(neighbor_bench PRIVATE sievebench::solver sievebench_warnings)
