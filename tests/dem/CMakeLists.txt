trench_add_test(dem_tests
  SOURCES test_contact_terms.cpp test_two_body.cpp test_many_body.cpp test_checkpoint.cpp
  LIBS trench_dem)
