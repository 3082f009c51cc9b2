set(DEM_TEST_SOURCES test_contact_terms.cpp test_two_body.cpp test_many_body.cpp test_checkpoint.cpp
                     test_checkpoint_fuzz_regressions.cpp test_random.cpp test_periodic.cpp
                     test_bonds.cpp test_soil_bin.cpp test_term_registry.cpp test_soil_bin_terms.cpp test_normal_linear.cpp
                     test_history.cpp)
trench_add_test(dem_tests SOURCES ${DEM_TEST_SOURCES} LIBS trench_dem)
