# viz_offscreen: the only folder that uses VTK (DESIGN.md §2). Offscreen snapshots, ParaView
# series (.vtp + .pvd), PNG plots through VTK charts, and a PNG statistics helper.
#
# Components beyond those cmake/Dependencies.cmake asks for: RenderingAnnotation (scalar bar and
# legend box). Asked for here until the top-level list carries it.
find_package(VTK 9 REQUIRED COMPONENTS RenderingAnnotation)
# Debian's VTK 9.1 renders offscreen through GLX; libX11 is used to detect a missing X server
# before VTK would abort() on it.
find_package(X11 REQUIRED)

add_library(trench_viz STATIC
  views.cpp
  display.cpp
  atomic_file.cpp
  colour.cpp
  render_util.cpp
  snapshot.cpp
  paraview.cpp
  plot.cpp
  contour.cpp
  png_stats.cpp)
target_include_directories(trench_viz PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_viz
  PUBLIC Eigen3::Eigen
  PRIVATE
    VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOImage
    VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingAnnotation
    VTK::InteractionStyle VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2
    X11::X11)
# VTK 9 object factories (OpenGL2 render window, FreeType text, context 2D device) are
# registered by the autoinit definitions; without them vtkRenderWindow::New() returns nullptr.
vtk_module_autoinit(TARGETS trench_viz MODULES
  VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingAnnotation
  VTK::InteractionStyle VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2
  VTK::RenderingContext2D VTK::IOXML VTK::IOImage)
