# viz_offscreen tests. They render through GLX and need an X server: run them as
#   xvfb-run -a ctest -L viz
# (without one they fail with viz::DisplayError's message; `ctest -LE viz` skips them).
trench_add_test(viz_offscreen_tests
  SOURCES test_snapshot.cpp test_plot.cpp test_paraview.cpp test_display.cpp test_png_stats.cpp
  LIBS trench_viz VTK::IOXML VTK::IOXMLParser VTK::CommonDataModel VTK::IOImage VTK::CommonCore
  LABELS viz)
vtk_module_autoinit(TARGETS viz_offscreen_tests MODULES VTK::IOXML VTK::IOImage)

# Not a test: times a 150,000-particle snapshot (`xvfb-run -a viz_snapshot_bench 150000 1600 900`).
add_executable(viz_snapshot_bench bench_snapshot.cpp)
target_include_directories(viz_snapshot_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(viz_snapshot_bench PRIVATE trench_viz)
