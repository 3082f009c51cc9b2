#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz/, issue #23) with clang, -fsanitize=fuzzer,address,
# undefined, and runs each for a bounded time, one at a time in one process (as -jobs=1 would, without
# the extra child), printing the executions.
#
#   scripts/fuzz.sh [SECONDS_PER_HARNESS] [HARNESS...]     default 60 s, every harness
#
# Needs Debian's clang 14 with its sanitizer and libFuzzer runtimes, which the default build does
# not (so they are not in scripts/setup.sh):
#   apt-get install clang-14 libclang-rt-14-dev libfuzzer-14-dev
# Environment: TRENCH_FUZZ_BUILD_DIR (default build-fuzz), TRENCH_JOBS (build jobs, default 2),
# TRENCH_FUZZ_OUT (corpora, crashes and logs; default build-fuzz/fuzz-out), TRENCH_FUZZ_RUNS (stop a
# harness after this many executions, e.g. 1000000, as well as after SECONDS; default: time only),
# TRENCH_FUZZ_MAX_LEN (the longest input, default 65536 bytes, 4096 for meshes),
# TRENCH_FUZZ_SAN=undefined (fuzz with UBSan only, in build-fuzz-ubsan, then replay the whole corpus
# once under ASan+UBSan+LeakSanitizer in build-fuzz: for the OBJ reader, where assimp 5.2.5 fills a
# 16 MB buffer for every file and ASan's page faults on it cut the rate to ~130 a second).
# Seeds come from cases/, meshes/ and the test fixtures (cases/concealed recordings); the corpus
# a run grows is kept in TRENCH_FUZZ_OUT/corpus/NAME and reused by the next run. A crash, leak,
# timeout or sanitizer report stops that harness, leaves its input in TRENCH_FUZZ_OUT/crashes/ and
# makes the script exit non-zero; the input then becomes a regression test in the normal suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
secs="${1:-60}"
shift || true
san="${TRENCH_FUZZ_SAN:-address,undefined}"
asan_build="$root/build-fuzz"
build="${TRENCH_FUZZ_BUILD_DIR:-$asan_build}"
[ "$san" = undefined ] && build="${TRENCH_FUZZ_BUILD_DIR:-$root/build-fuzz-ubsan}"
out="${TRENCH_FUZZ_OUT:-$asan_build/fuzz-out}"
jobs="${TRENCH_JOBS:-2}"
cc=clang-14 cxx=clang++-14
command -v "$cxx" >/dev/null || { echo "fuzz.sh: $cxx not found (apt-get install clang-14 libclang-rt-14-dev libfuzzer-14-dev)" >&2; exit 2; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

all=(fuzz_scene fuzz_soil_bin_case fuzz_trench_case fuzz_lab_case fuzz_calibration_plan fuzz_validation_plan
     fuzz_recording fuzz_force_csv fuzz_profiles_csv fuzz_lab_csv fuzz_mesh_stl fuzz_mesh_obj fuzz_checkpoint)
[ $# -gt 0 ] && all=("$@")

configure() {
CC=$cc CXX=$cxx cmake -S "$root" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRENCH_FUZZ=ON -DTRENCH_FUZZ_SANITIZERS="$2" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
  -DTRENCH_WITH_VTK=OFF -DTRENCH_BUILD_TESTS=OFF -DTRENCH_WITH_MPI=OFF "${launcher[@]}" >/dev/null
cmake --build "$1" -j "$jobs" --target "${all[@]}"
}
configure "$build" "$san"
[ "$san" = undefined ] && configure "$asan_build" address,undefined

# Seeds per harness: the shipped files of the kind the harness reads.
seed() {
  local name="$1" dir="$out/seeds/$1"
  rm -rf "$dir"; mkdir -p "$dir"
  case "$name" in
    fuzz_scene) cp "$root"/cases/demo_cohesive_bed.toml "$dir"/ ;;
    fuzz_soil_bin_case) cp "$root"/cases/soil_bin_*.toml "$dir"/ ;;
    fuzz_trench_case) cp "$root"/cases/trench_*.toml "$root"/cases/validation/trench_quick.toml "$dir"/ ;;
    fuzz_lab_case) cp "$root"/cases/lab/*.toml "$dir"/ ;;
    fuzz_calibration_plan) for f in "$root"/cases/calibration/*.toml; do if grep -q '^\[calibration\]' "$f"; then cp "$f" "$dir"/; fi; done
                           cp "$root"/tests/apps/calibrate_mpi/plan.toml "$dir"/mpi_plan.toml ;;
    fuzz_validation_plan) for f in "$root"/cases/validation/*.toml; do if grep -q '^\[validation\]' "$f"; then cp "$f" "$dir"/; fi; done ;;
    fuzz_recording) for r in "$root"/cases/concealed/rec_0[1-3] "$root"/cases/field_paper; do cp "$r"/recording.toml "$dir/$(basename "$r").toml"; done ;;
    fuzz_force_csv|fuzz_profiles_csv)
      local f=${name#fuzz_}; f=${f%_csv}.csv
      cp "$root/cases/concealed/rec_01/$f" "$dir"/rec_01.csv
      # a short one too: the header and the first rows
      head -c 2000 "$root/cases/concealed/rec_01/$f" > "$dir"/short.csv ;;
    fuzz_lab_csv) cp "$root"/cases/field_paper/lab.csv "$dir"/ ;;
    fuzz_mesh_stl) cp "$root"/meshes/*.stl "$dir"/
                   printf 'solid t\nfacet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\nfacet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid t\n' > "$dir"/two_facets.stl ;;
    fuzz_mesh_obj) find "$root"/meshes "$root"/tests -name '*.obj' -exec cp {} "$dir"/ \; 
                   printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n' > "$dir"/tetra.obj
                   printf '# cube, quads\no cube\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nvn 0 0 1\nvt 0 0\ng sides\nusemtl steel\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2/1 3/1 7/1 6/1\nf 3//1 4//1 8//1 7//1\nf 4 1 5 8\n' > "$dir"/cube.obj ;;
    fuzz_checkpoint) TRENCH_FUZZ_CHECKPOINT_SEEDS="$dir" OMP_NUM_THREADS=1 "$build/fuzz/$name" ;;
  esac
}

mkdir -p "$out/crashes" "$out/logs"
status=0
printf '%-24s %12s %10s %8s  %s\n' harness executions exec/s seconds result
for name in "${all[@]}"; do
  seed "$name"
  corpus="$out/corpus/$name"
  mkdir -p "$corpus"
  log="$out/logs/$name.log"
  rc=0
  # meshes: small inputs (assimp's per-file cost dominates; the seeds' facets are what matters)
  maxlen=65536
  runs_opt=()
  [ -n "${TRENCH_FUZZ_RUNS:-}" ] && runs_opt=(-runs="$TRENCH_FUZZ_RUNS")
  case "$name" in fuzz_mesh_*) maxlen=4096 ;; esac
  maxlen="${TRENCH_FUZZ_MAX_LEN:-$maxlen}"
  ( cd "$out" && OMP_NUM_THREADS=1 ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "$build/fuzz/$name" -max_total_time="$secs" "${runs_opt[@]}" -timeout=10 -rss_limit_mb=4096 \
        -max_len="$maxlen" -print_final_stats=1 -artifact_prefix="$out/crashes/$name-" \
        "$corpus" "$out/seeds/$name" ) >"$log" 2>&1 || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  speed=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  tsec=$(( speed > 0 ? runs / speed : 0 ))
  if [ "$rc" -eq 0 ]; then res=ok; else res="FINDING (rc $rc, see $log and $out/crashes/)"; status=1; fi
  if [ "$rc" -eq 0 ] && [ "$san" = undefined ]; then
    # every input of the grown corpus once more, under ASan+UBSan+LeakSanitizer
    rlog="$out/logs/$name.replay.log"
    ( cd "$out" && OMP_NUM_THREADS=1 ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "$asan_build/fuzz/$name" -runs=0 -timeout=10 -rss_limit_mb=4096 -max_len="$maxlen" \
          -artifact_prefix="$out/crashes/$name-replay-" "$corpus" "$out/seeds/$name" ) >"$rlog" 2>&1 || rc=$?
    inputs=$(find "$corpus" "$out/seeds/$name" -type f | wc -l)
    if [ "$rc" -eq 0 ]; then res="ok (UBSan; corpus of $inputs replayed clean under ASan+LSan)"
    else res="FINDING in the ASan replay (rc $rc, see $rlog)"; status=1; fi
  fi
  printf '%-24s %12s %10s %8s  %s\n' "$name" "$runs" "$speed" "$tsec" "$res"
done
exit $status
