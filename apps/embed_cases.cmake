# Generates trench_embedded_cases.hpp with the default case files as string literals and the
# default shovel mesh (meshes/shovel_default.stl) as a byte array, so the main job runs from any
# folder without the source tree.
file(READ ${SRC_DIR}/cases/demo_cohesive_bed.toml DEMO)
file(READ ${SRC_DIR}/cases/trench_default.toml TRENCH)
file(READ ${SRC_DIR}/meshes/shovel_default.stl STL HEX)
string(LENGTH "${STL}" STL_HEXLEN)
math(EXPR STL_SIZE "${STL_HEXLEN} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," STL_BYTES "${STL}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" STL_BYTES "${STL_BYTES}")
file(WRITE ${OUT}.tmp "#pragma once\n#include <cstddef>\nnamespace trench::embedded {\n"
  "inline const char* demo_case = R\"TRENCHCASE(${DEMO})TRENCHCASE\";\n"
  "inline const char* trench_default_case = R\"TRENCHCASE(${TRENCH})TRENCHCASE\";\n"
  "inline constexpr unsigned char shovel_stl[] = {\n${STL_BYTES}};\n"
  "inline constexpr std::size_t shovel_stl_size = ${STL_SIZE};\n}\n")
file(RENAME ${OUT}.tmp ${OUT})
