# Service integration tests: the real `sievebench` binary in real processes on one database.
# integration_test(<stem>): tests/integration/<stem>.cpp as integration_<stem>, told the binary's path.
function(integration_test stem)
  sievebench_add_test(integration_${stem} LABELS integration SOURCES ${stem}.cpp
                      LIBS sievebench::jobs sievebench::db)
  target_compile_definitions(integration_${stem} PRIVATE SIEVEBENCH_EXE="$<TARGET_FILE:sievebench>")
  add_dependencies(integration_${stem} sievebench)
endfunction()

foreach(stem service_test submit_input_test chart_test study_test fuzz_input_test rank_demo_test
             predict_test file_safety_test)
  integration_test(${stem})
endforeach()

# The report test runs tests/integration/report_browser_check.py (headless chromium, when installed).
integration_test(report_test)
target_compile_definitions(integration_report_test PRIVATE SIEVEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
