# Virtual lab tests (issue #5 §1): angle of repose (lifted cylinder), direct shear, direct tension.
# dem/ only (the rings and the cylinder are dem walls); no VTK here.
add_library(trench_lab STATIC lab_soil.cpp fit.cpp aor.cpp specimen.cpp shear.cpp grip.cpp tension.cpp)
target_include_directories(trench_lab PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trench_lab PUBLIC trench_dem)
