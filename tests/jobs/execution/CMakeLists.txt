sievebench_add_test(jobs_submit_test LABELS unit SOURCES submit_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_worker_test LABELS unit SOURCES worker_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_pool_test LABELS unit SOURCES pool_test.cpp LIBS sievebench::jobs)
add_subdirectory(slurm)
