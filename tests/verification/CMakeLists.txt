sievebench_add_test(verification_free_fall_test LABELS verification SOURCES free_fall_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_restitution_test LABELS verification SOURCES restitution_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_friction_test LABELS verification SOURCES friction_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_gaudin_test LABELS verification SOURCES gaudin_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_lift_off_test LABELS verification SOURCES lift_off_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_moving_deck_contact_test LABELS verification SOURCES moving_deck_contact_test.cpp
                    LIBS sievebench::solver)
sievebench_add_test(verification_run_bookkeeping_test LABELS verification SOURCES run_bookkeeping_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_rigid_body_test LABELS verification SOURCES rigid_body_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_clump_test LABELS verification SOURCES clump_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_integrator_free_fall_test LABELS verification SOURCES integrator_free_fall_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_integrator_contact_test LABELS verification SOURCES integrator_contact_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_integrator_rotation_test LABELS verification SOURCES integrator_rotation_test.cpp LIBS sievebench::solver)
sievebench_add_test(verification_integrator_stability_test LABELS verification SOURCES integrator_stability_test.cpp LIBS sievebench::solver)

# The same suites with threads on (docs/threading.md): the scenes of tests/solver/test_scenes.h run
# with SIEVEBENCH_TEST_THREADS threads. Two suites with many-particle runs (clumps, bookkeeping).
foreach(t verification_clump_test verification_run_bookkeeping_test)
  gtest_discover_tests(${t} TEST_SUFFIX .threads2 DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS verification ENVIRONMENT SIEVEBENCH_TEST_THREADS=2
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
sievebench_add_test(verification_hertz_test LABELS verification SOURCES hertz_test.cpp LIBS sievebench::solver)
