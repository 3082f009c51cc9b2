cmake_minimum_required(VERSION 3.25)
# C is enabled because VTK 9.1's CMake config refers to MPI::MPI_C (DESIGN.md §8).
project(trench_simulation VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(TRENCH_WITH_VTK "Build viz_offscreen (VTK 9 offscreen snapshots)" ON)
option(TRENCH_BUILD_TESTS "Build the Catch2 test suite" ON)
# Opt-in: code tuned for the building machine's CPU (AVX2/AVX-512 where present). Off by default,
# so that the binaries and the reference results stay portable; bench/RESULTS.md measures both.
option(TRENCH_NATIVE "Compile with -march=native (not portable)" OFF)
if(TRENCH_NATIVE)
  add_compile_options(-march=native)
endif()

include(cmake/Dependencies.cmake)
include(cmake/Sanitizers.cmake)

add_compile_options(-Wall -Wextra)

add_subdirectory(dem)
add_subdirectory(tool)
add_subdirectory(coupling)
add_subdirectory(lab)
add_subdirectory(calibration)
add_subdirectory(diagnosis)
add_subdirectory(case_io)
add_subdirectory(runs)
add_subdirectory(coupling/job)
add_subdirectory(validation)
if(TRENCH_WITH_VTK)
  add_subdirectory(viz_offscreen)
endif()
add_subdirectory(apps)

if(TRENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
