sievebench_add_test(jobs_chart_test LABELS unit SOURCES chart_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_chart_cd_test LABELS unit SOURCES chart_cd_test.cpp LIBS sievebench::jobs)
