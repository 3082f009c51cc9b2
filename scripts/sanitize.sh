#!/usr/bin/env bash
# Builds the project and its unit tests under a sanitizer in a separate folder and runs the fast
# tests (issue #23). Not run by CI (its time is the lead's call; the wall times are in the README).
#
#   scripts/sanitize.sh address   gcc, -fsanitize=address,undefined (ASan + UBSan, LeakSanitizer
#                                 on), -O1 -g1; every CTest test but the `slow` label and
#                                 the whole-run tests listed in $skip below (TRENCH_SAN_ALL=1:
#                                 those too); folder build-asan
#   scripts/sanitize.sh thread    clang 14 with LLVM's OpenMP runtime (libomp) and its ThreadSanitizer
#                                 tool, archer (libarcher.so); the dem tests that run threaded; folder
#                                 build-tsan. libgomp (gcc's OpenMP) is not built with TSan, so a
#                                 gcc TSan build reports its barriers and reductions as races: this
#                                 mode does not use it.
#
# Environment: TRENCH_SAN_BUILD_DIR (build folder), TRENCH_JOBS (build and test jobs, default 2),
# TRENCH_SAN_TESTS (a ctest -R regex instead of the default selection).
# Packages (Debian 12): address: gcc (build-essential); thread: clang-14 libomp-14-dev
#   apt-get install clang-14 libomp-14-dev libclang-rt-14-dev
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-address}"
jobs="${TRENCH_JOBS:-2}"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo)
start=$(date +%s)

case "$mode" in
  address)
    build="${TRENCH_SAN_BUILD_DIR:-$root/build-asan}"
    CC=gcc CXX=g++ cmake -S "$root" -B "$build" -G Ninja "${flags[@]}" "${launcher[@]}" -DTRENCH_SANITIZE=address \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >/dev/null
    cmake --build "$build" -j "$jobs"
    # The unit tests: every test but the `slow` label and the whole-run tests below, each 20 s to
    # 8 min in Release and 3-5 x that under ASan (a trench run end to end, its resume and
    # file-system runs, an MPI calibration, a concealed diagnosis, the tiny lab tests, soil-bin
    # determinism). TRENCH_SAN_ALL=1 runs those too.
    skip='trench_e2e_|trench_resume_|calibrate_mpi_|concealed_ci_|run_replaces_|full_disk_|output_folder_that_|unwritable_output_|^tiny AoR|^tiny shear|generation is deterministic'
    [ -n "${TRENCH_SAN_ALL:-}" ] && skip='^$'
    sel=(-LE slow -E "$skip")
    [ -n "${TRENCH_SAN_TESTS:-}" ] && sel=(-R "$TRENCH_SAN_TESTS")
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    export LSAN_OPTIONS="suppressions=$root/scripts/sanitize-lsan.supp:print_suppressions=0"
    cd "$build"
    xvfb-run -a -s "-screen 0 1920x1080x24" ctest --output-on-failure "${sel[@]}" -j "$jobs" --timeout 1800
    ;;
  thread)
    build="${TRENCH_SAN_BUILD_DIR:-$root/build-tsan}"
    CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja "${flags[@]}" "${launcher[@]}" -DTRENCH_SANITIZE=thread \
      -DTRENCH_WITH_VTK=OFF -DTRENCH_WITH_MPI=OFF \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" >/dev/null
    targets=(dem_tests)
    cmake --build "$build" -j "$jobs" --target "${targets[@]}"
    # archer: LLVM's OpenMP tool that tells TSan about libomp's barriers, tasks and reductions.
    archer=$(ls /usr/lib/llvm-14/lib/libarcher.so 2>/dev/null || true)
    [ -n "$archer" ] || { echo "sanitize.sh: libarcher.so not found (apt-get install libomp-14-dev)" >&2; exit 2; }
    export OMP_TOOL_LIBRARIES="$archer"
    export TSAN_OPTIONS="ignore_noninstrumented_modules=1:halt_on_error=0:second_deadlock_stack=1"
    export ARCHER_OPTIONS="verbose=1"
    export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"
    # the dem tests that run the OpenMP loops (2 threads and more particles than
    # parallel_min_particles): the determinism tests at 1 and 2 threads, the threaded bonds and
    # the periodic tests (ctest -R matches test names, not executables)
    sel=(-R "${TRENCH_SAN_TESTS:-thread count|two threads|periodic}")
    cd "$build"
    ctest --output-on-failure "${sel[@]}" -j 1 --timeout 1800
    ;;
  *) echo "usage: scripts/sanitize.sh [address|thread]" >&2; exit 2 ;;
esac
echo "sanitize.sh $mode: clean, $(( $(date +%s) - start )) s wall"
