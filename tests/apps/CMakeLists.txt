# Tests of the case readers and run plumbing in apps/ (the command line itself is thin).
set(APPS_TEST_SOURCES test_scene_case.cpp)
foreach(src test_soil_bin_case.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    list(APPEND APPS_TEST_SOURCES ${src})
  endif()
endforeach()
trench_add_test(apps_tests SOURCES ${APPS_TEST_SOURCES} LIBS trench_apps_core)
