sievebench_add_test(fitting_model_registry_test LABELS unit SOURCES model_registry_test.cpp LIBS sievebench::fitting)
sievebench_add_test(fitting_fit_test LABELS unit SOURCES fit_test.cpp LIBS sievebench::fitting)
sievebench_add_test(fitting_select_test LABELS unit SOURCES select_test.cpp LIBS sievebench::fitting)
sievebench_add_test(fitting_nist_misra1a_test LABELS verification SOURCES nist_misra1a_test.cpp LIBS sievebench::fitting)
sievebench_add_test(fitting_coverage_test LABELS verification SOURCES coverage_test.cpp LIBS sievebench::fitting)
sievebench_add_test(fitting_identification_test LABELS verification SOURCES identification_test.cpp LIBS sievebench::fitting)

# Benchmark executable, not a test: all models on one 3-class run (report in BENCHMARKS.md).
add_executable(fitting_bench fit_bench.cpp)
target_link_libraries(fitting_bench PRIVATE sievebench::fitting sievebench_test_support sievebench_warnings)
sievebench_add_test(fitting_benchmark_stats_test LABELS unit SOURCES benchmark_stats_test.cpp LIBS sievebench::fitting)
sievebench_add_test(fitting_gaussian_process_test LABELS unit SOURCES gaussian_process_test.cpp LIBS sievebench::fitting)
sievebench_add_test(fitting_weighted_fixed_test LABELS unit SOURCES weighted_fixed_test.cpp LIBS sievebench::fitting)
