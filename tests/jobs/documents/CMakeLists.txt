sievebench_add_test(jobs_scene_json_test LABELS unit SOURCES scene_json_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_sweep_spec_test LABELS unit SOURCES sweep_spec_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_example_scene_test LABELS unit SOURCES example_scene_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_convert_test LABELS unit SOURCES convert_test.cpp LIBS sievebench::jobs sievebench_version)
sievebench_add_test(jobs_liggghts_export_test LABELS unit SOURCES liggghts_export_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_design_test LABELS unit SOURCES design_test.cpp LIBS sievebench::jobs)
sievebench_add_test(jobs_gauge_scene_test LABELS unit SOURCES gauge_scene_test.cpp LIBS sievebench_jobs_documents)
# The packing CSV reader moved from solver/ to jobs/documents/ (the test keeps its name).
sievebench_add_test(solver_packing_csv_test LABELS unit SOURCES packing_csv_test.cpp LIBS sievebench_jobs_documents)
