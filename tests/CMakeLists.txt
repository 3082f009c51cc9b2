# Catch2 v2 (Debian 12). One executable per source folder; tests mirror the source layout.
include(Catch)
add_library(trench_catch_main OBJECT catch_main.cpp)
target_link_libraries(trench_catch_main PUBLIC Catch2::Catch2)

# Under AddressSanitizer (scripts/sanitize.sh address) the tests that render (label viz) run with
# libasan and Mesa's software driver preloaded: Mesa dlopens swrast_dri.so and unloads it at exit,
# and LeakSanitizer then reports what the driver keeps for the life of the process (its data is
# unmapped, so nothing refers to it any more) as leaked from an "<unknown module>". Kept loaded, the
# driver's allocations stay reachable and a real leak is still reported with its stack.
set(TRENCH_ASAN_VIZ_PRELOAD "")
if(TRENCH_SANITIZE STREQUAL "address")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE _asan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_file(TRENCH_SWRAST_DRI swrast_dri.so PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri NO_DEFAULT_PATH)
  if(EXISTS "${_asan_lib}" AND TRENCH_SWRAST_DRI)
    set(TRENCH_ASAN_VIZ_PRELOAD "LD_PRELOAD=${_asan_lib}:${TRENCH_SWRAST_DRI}")
  endif()
endif()

# trench_add_test(NAME SOURCES... LIBS ... [LABELS ...])
function(trench_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:trench_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TRENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(props)
  if(T_LABELS)
    list(APPEND props LABELS "${T_LABELS}")
  endif()
  if(TRENCH_ASAN_VIZ_PRELOAD AND "viz" IN_LIST T_LABELS)
    list(APPEND T_ENVIRONMENT "${TRENCH_ASAN_VIZ_PRELOAD}")
  endif()
  if(T_ENVIRONMENT)
    list(APPEND props ENVIRONMENT "${T_ENVIRONMENT}")
  endif()
  if(props)
    catch_discover_tests(${name} PROPERTIES ${props})
  else()
    catch_discover_tests(${name})
  endif()
endfunction()

foreach(sub dem tool coupling lab calibration diagnosis case_io runs validation apps bench)
  add_subdirectory(${sub})
endforeach()
if(TRENCH_WITH_VTK)
  add_subdirectory(viz_offscreen)
endif()
