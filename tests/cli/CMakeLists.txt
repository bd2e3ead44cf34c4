# CLI tests: the real `sievebench` binary run as a process on files written by the test.
sievebench_add_test(cli_fit_csv_test LABELS integration SOURCES fit_csv_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_fit_csv_test PRIVATE SIEVEBENCH_EXE="$<TARGET_FILE:sievebench>")
add_dependencies(cli_fit_csv_test sievebench)
sievebench_add_test(cli_vtk_output_test LABELS integration SOURCES vtk_output_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_vtk_output_test PRIVATE SIEVEBENCH_EXE="$<TARGET_FILE:sievebench>")
add_dependencies(cli_vtk_output_test sievebench)
