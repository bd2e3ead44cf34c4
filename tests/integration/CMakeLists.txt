# Service integration tests: the real `sievebench` binary in real processes on one database.
# integration_test(<stem>): tests/integration/<stem>.cpp as integration_<stem>, told the binary's path.
function(integration_test stem)
  sievebench_add_test(integration_${stem} LABELS integration SOURCES ${stem}.cpp
                      LIBS sievebench::jobs sievebench::db)
  target_compile_definitions(integration_${stem} PRIVATE SIEVEBENCH_EXE="$<TARGET_FILE:sievebench>")
  add_dependencies(integration_${stem} sievebench)
endfunction()

foreach(stem service_test submit_input_test chart_test study_test fuzz_input_test rank_demo_test
             predict_test file_safety_test sieve_intervals_test)
  integration_test(${stem})
endforeach()

# Every command block of README.md runs as written (tests/integration/readme_examples_test.sh says
# how blocks are extracted and marked); the runner's own self-test first.
add_test(NAME integration_readme_examples_selftest
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples_test.sh --self-test $<TARGET_FILE:sievebench>)
add_test(NAME integration_readme_examples_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples_test.sh $<TARGET_FILE:sievebench>
                 ${PROJECT_SOURCE_DIR}/README.md)
set_tests_properties(integration_readme_examples_selftest PROPERTIES LABELS integration TIMEOUT 60)
set_tests_properties(integration_readme_examples_test PROPERTIES LABELS integration TIMEOUT 1800)
# The report test runs tests/integration/report_browser_check.py (headless chromium, when installed).
integration_test(report_test)
target_compile_definitions(integration_report_test PRIVATE SIEVEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
