# diagnosis: recordings, residuals and their location, candidate effects (issue #7). Recordings
# and residuals are pure data and statistics; the effects change a trench set-up (DEM materials,
# bonds, the track) and so depend on coupling/ (DESIGN.md §2). The CSV reader comes from
# calibration/.
find_package(Boost 1.74 REQUIRED)          # Boost.Math is header-only

# Candidate effects: one file each (diagnosis/effects/<name>.cpp), found here by the glob (CMake
# re-globs at build time when a file is added) and listed once in the checked-in table
# effects_registry.cpp.
file(GLOB DIAGNOSIS_EFFECTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/effects/*.cpp)

add_library(trench_diagnosis STATIC
  recording.cpp
  recording_write.cpp
  recording_checks.cpp
  residuals.cpp
  residual_noise.cpp
  residual_locate.cpp
  effects.cpp
  effects_support.cpp
  effects_registry.cpp
  effects_synth.cpp
  diagnose.cpp
  diagnose_context.cpp
  report.cpp
  candidates.cpp
  scalars.cpp
  systematic.cpp
  ${DIAGNOSIS_EFFECTS})
target_include_directories(trench_diagnosis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_diagnosis PUBLIC trench_coupling trench_dem
  PRIVATE trench_calibration Boost::headers nlohmann_json::nlohmann_json)
# toml++ (recording.cpp) is used header-only from /usr/include, as case_io/case_reader.cpp uses it:
# Debian's tomlplusplus::tomlplusplus target would switch to the compiled library instead.
