set(DEM_TEST_SOURCES test_contact_terms.cpp test_two_body.cpp test_many_body.cpp test_checkpoint.cpp
                     test_checkpoint_fuzz_regressions.cpp test_random.cpp test_periodic.cpp
                     test_bonds.cpp test_bond_formation.cpp test_bond_state.cpp test_soil_bin.cpp test_term_registry.cpp test_soil_bin_terms.cpp
                     test_history.cpp)
trench_add_test(dem_tests SOURCES ${DEM_TEST_SOURCES} LIBS trench_dem)

# One test file per contact term, tests/dem/terms/test_<term>.cpp beside dem/terms/<term>.hpp (a
# term's test may read cases through the one interaction reader): a new term's test needs no line here.
file(GLOB DEM_TERM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/terms/test_*.cpp)
if(DEM_TERM_TEST_SOURCES)
  trench_add_test(dem_terms_tests SOURCES ${DEM_TERM_TEST_SOURCES} LIBS trench_dem trench_case_io)
endif()
