# Sanitizer and fuzzing builds (issue #23). Neither is on by default; scripts/sanitize.sh and
# scripts/fuzz.sh configure a separate build folder with them.
#   TRENCH_SANITIZE=address  AddressSanitizer + UndefinedBehaviorSanitizer (gcc or clang)
#   TRENCH_SANITIZE=thread   ThreadSanitizer (see scripts/sanitize.sh about OpenMP)
#   TRENCH_FUZZ=ON           libFuzzer harnesses in tests/fuzz (clang only); every target is
#                            compiled with -fsanitize=fuzzer-no-link,address,undefined
#   TRENCH_FUZZ_SANITIZERS   the sanitizers of the fuzz build (default address,undefined);
#                            `undefined` alone is for harnesses whose library work ASan slows
#                            too much (the OBJ reader: scripts/fuzz.sh, TRENCH_FUZZ_SAN); their
#                            corpus is then replayed under address,undefined
set(TRENCH_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread' (TSan)")
set_property(CACHE TRENCH_SANITIZE PROPERTY STRINGS "" address thread)
option(TRENCH_FUZZ "Build the libFuzzer harnesses in tests/fuzz (needs clang)" OFF)
set(TRENCH_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the fuzz build: address,undefined or undefined")

if(TRENCH_SANITIZE STREQUAL "address")
  set(_trench_san -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
elseif(TRENCH_SANITIZE STREQUAL "thread")
  set(_trench_san -fsanitize=thread -fno-omit-frame-pointer)
elseif(NOT TRENCH_SANITIZE STREQUAL "")
  message(FATAL_ERROR "TRENCH_SANITIZE must be '', 'address' or 'thread', not '${TRENCH_SANITIZE}'")
endif()

if(TRENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TRENCH_FUZZ=ON needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
  endif()
  if(TRENCH_SANITIZE STREQUAL "thread")
    message(FATAL_ERROR "TRENCH_FUZZ=ON runs with ASan+UBSan; it does not combine with TRENCH_SANITIZE=thread")
  endif()
  if(NOT TRENCH_FUZZ_SANITIZERS MATCHES "^(address,undefined|undefined)$")
    message(FATAL_ERROR "TRENCH_FUZZ_SANITIZERS must be 'address,undefined' or 'undefined', not '${TRENCH_FUZZ_SANITIZERS}'")
  endif()
  set(_trench_san -fsanitize=fuzzer-no-link,${TRENCH_FUZZ_SANITIZERS} -fno-omit-frame-pointer
                  -fno-sanitize-recover=undefined)
endif()

if(_trench_san)
  add_compile_options(${_trench_san})
  add_link_options(${_trench_san})
  message(STATUS "Sanitizer flags: ${_trench_san}")
endif()
