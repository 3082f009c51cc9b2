# The lab jobs (lab/job/lab_job.hpp): a lab case to its run folder, for `lab aor|shear` and the
# in-process runs of `calibrate` under MPI. A library of its own beside trench_lab: it reads the
# case (case_io/, which depends on lab/) and writes through runs/. No VTK: the pictures are injected.
add_library(trench_lab_job STATIC lab_job.cpp)
target_include_directories(trench_lab_job PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_lab_job PUBLIC trench_lab trench_case_io trench_runs trench_dem nlohmann_json::nlohmann_json)
