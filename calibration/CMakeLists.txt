# calibration: designs of experiments, regression, ANOVA, inverse solves. No DEM (DESIGN.md §2).
find_package(Boost 1.74 REQUIRED)          # Boost.Math is header-only
find_package(NLopt REQUIRED)               # NLopt::nlopt (local solver of the inverse solve)

add_library(trench_calibration STATIC
  coding.cpp
  csv.cpp
  designs.cpp
  terms.cpp
  regression.cpp
  screening.cpp
  inverse.cpp
  envelope_solve.cpp
  refinement.cpp
  direct_search.cpp
  doe_report.cpp)
target_include_directories(trench_calibration PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_calibration
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE Boost::headers NLopt::nlopt)
add_subdirectory(pipeline)
