# Every dependency comes from a Debian 12 package; scripts/setup.sh installs them.
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus QUIET)          # header-only; Debian ships a CMake config
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Bullet: Debian installs float and double builds side by side. Only the double one is used
# (DESIGN.md §8): BulletConfig-float64.cmake, -DBT_USE_DOUBLE_PRECISION, *-float64 libraries.
find_file(TRENCH_BULLET_F64_CONFIG BulletConfig-float64.cmake
          PATHS /usr/lib/x86_64-linux-gnu/cmake/bullet /usr/lib/cmake/bullet
          PATH_SUFFIXES bullet REQUIRED)
include(${TRENCH_BULLET_F64_CONFIG})
add_library(trench_bullet INTERFACE)
target_compile_definitions(trench_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_include_directories(trench_bullet SYSTEM INTERFACE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
foreach(lib BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
  find_library(TRENCH_LIB_${lib} ${lib} PATHS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS} REQUIRED)
  target_link_libraries(trench_bullet INTERFACE ${TRENCH_LIB_${lib}})
endforeach()

find_package(assimp REQUIRED)
find_package(CGAL REQUIRED)
find_package(Catch2 2 REQUIRED)

# Open MPI for `calibrate` across machines (issue #5): optional, the build works without it.
option(TRENCH_WITH_MPI "calibrate can run under mpirun (needs libopenmpi-dev)" ON)
if(TRENCH_WITH_MPI)
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    message(STATUS "MPI found: calibrate runs under mpirun")
  else()
    message(STATUS "MPI not found: calibrate runs on one machine only")
  endif()
endif()

if(TRENCH_WITH_VTK)
  find_package(MPI QUIET COMPONENTS C)   # VTK 9.1's config refers to MPI::MPI_C
  find_package(VTK 9 REQUIRED COMPONENTS
    CommonCore CommonDataModel IOXML RenderingCore RenderingOpenGL2 RenderingAnnotation
    RenderingFreeType InteractionStyle IOImage ChartsCore ViewsContext2D RenderingContextOpenGL2)
endif()
