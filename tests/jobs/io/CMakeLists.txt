sievebench_add_test(jobs_canonical_test LABELS unit SOURCES canonical_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_atomic_file_test LABELS unit SOURCES atomic_file_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_json_text_test LABELS unit SOURCES json_text_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_csv_test LABELS unit SOURCES csv_test.cpp LIBS sievebench_jobs_io)
