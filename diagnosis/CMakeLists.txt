# diagnosis: recordings, residuals and their location (issue #7). Pure data and statistics, no
# DEM (DESIGN.md §2); the CSV reader comes from calibration/.
find_package(Boost 1.74 REQUIRED)          # Boost.Math is header-only

add_library(trench_diagnosis STATIC
  recording.cpp
  residuals.cpp)
target_include_directories(trench_diagnosis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_diagnosis PRIVATE trench_calibration Boost::headers)
# toml++ (recording.cpp) is used header-only from /usr/include, as apps/case_reader.cpp uses it:
# Debian's tomlplusplus::tomlplusplus target would switch to the compiled library instead.
