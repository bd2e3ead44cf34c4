# Service benchmarks (run on demand, not tests): service_bench (submit of a 10 000-case sweep, per-job
# queue overhead of the worker path) and throughput.sh (work -j 2 vs -j 1 on a CPU-bound sweep).
add_executable(service_bench service_bench.cpp)
target_link_libraries(service_bench PRIVATE sievebench::jobs sievebench_warnings)
