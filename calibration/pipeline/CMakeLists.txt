# The calibration pipeline behind `calibrate` (issue #5 §3): the plan, the screen and ascent, the
# design, fit, verification, refinement, confirmation and direct route (one function per stage,
# stages.hpp), the report, and the DEM lab runs through the shared run cache (runs/). The
# statistics it uses stay in trench_calibration, which has no DEM (DESIGN.md §2).
add_library(trench_calibration_pipeline STATIC calibrate.cpp screen.cpp run_calibration.cpp run_envelope.cpp calibration_report.cpp lab_runs.cpp mpi_runs.cpp)
target_include_directories(trench_calibration_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_calibration_pipeline PUBLIC trench_calibration trench_case_io trench_runs trench_lab trench_dem
  Eigen3::Eigen nlohmann_json::nlohmann_json)
# `calibrate` under mpirun (mpi_runs.cpp): only where MPI is found (cmake/Dependencies.cmake).
if(TRENCH_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(trench_calibration_pipeline PUBLIC MPI::MPI_CXX)
  set_source_files_properties(mpi_runs.cpp PROPERTIES COMPILE_DEFINITIONS TRENCH_HAVE_MPI=1)
endif()
