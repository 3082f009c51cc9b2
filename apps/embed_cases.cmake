# Generates trench_embedded_cases.hpp with the default case files as string literals.
file(READ ${SRC_DIR}/cases/demo_cohesive_bed.toml DEMO)
file(WRITE ${OUT}.tmp "#pragma once\nnamespace trench::embedded {\ninline const char* demo_case = R\"TRENCHCASE(${DEMO})TRENCHCASE\";\n}\n")
file(RENAME ${OUT}.tmp ${OUT})
