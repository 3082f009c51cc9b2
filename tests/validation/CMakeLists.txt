# Closed-form tests of the analytical draft. Labelled `earthmoving`, not `validation`: they take
# milliseconds, and the `slow` label is the one `scripts/setup.sh test` leaves out.
trench_add_test(earthmoving_tests
  SOURCES
    test_earthmoving.cpp
  LIBS trench_validation
  LABELS earthmoving)

# `validate` (issue #6): the plan, the derived case texts, the comparison and its checks, and the
# trench case's include, on synthetic summaries (no DEM).
trench_add_test(validate_tests SOURCES test_validate.cpp test_bad_validation_plans.cpp LIBS trench_validation_pipeline)

# `validate --quick` end to end (issue #6, a few minutes): labelled `slow`, so the default
# suite leaves it out; `TRENCH_TEST_LABELS=slow bash scripts/setup.sh test` runs it.
if(TARGET trench-simulation)
  trench_add_test(quick_validation_tests SOURCES test_quick_validation.cpp LIBS nlohmann_json::nlohmann_json LABELS slow)
  target_compile_definitions(quick_validation_tests PRIVATE TRENCH_EXE="$<TARGET_FILE:trench-simulation>"
                             TRENCH_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(quick_validation_tests trench-simulation)
endif()
