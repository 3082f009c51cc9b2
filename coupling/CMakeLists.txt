# coupling: the only place that sees both the DEM and Bullet (DESIGN.md §1-2). Bullet headers
# appear only in rigid_world.cpp; the double-precision build comes with trench_bullet.
add_library(trench_coupling STATIC
  speed_profile.cpp
  rigid_world.cpp
  coupler.cpp
  trench_run.cpp
  measurements.cpp)
target_include_directories(trench_coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_coupling PUBLIC trench_tool trench_dem trench_bullet)
