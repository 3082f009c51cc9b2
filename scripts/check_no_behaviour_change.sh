#!/usr/bin/env bash
# Does a change leave the numbers alone? (issue #22: "Cached validation and calibration runs give
# byte-identical reports and JSON before and after. The default trench case ... gives identical
# numbers.") Runs the same things with two builds and compares what they wrote, byte for byte.
#
#   scripts/check_no_behaviour_change.sh BEFORE_EXE AFTER_EXE [WORK_DIR]
#
# BEFORE_EXE, AFTER_EXE: two trench-simulation executables (e.g. main's build/trench-simulation
# copied aside before the merge, and the merged one). WORK_DIR (default: a new folder under /tmp)
# receives WORK_DIR/before/... and WORK_DIR/after/...; nothing in the repository is written.
#
# What it runs (each part can be switched off or pointed elsewhere by the environment):
#   TRENCH=1          `run --case cases/trench_default.toml --threads 1 --no-pictures` on both;
#                     cmp force.csv and profiles.csv, and prints the draft of each.
#   CALIBRATIONS      space-separated PLAN=CACHE pairs: each CACHE/runs (the run cache of an
#                     earlier `calibrate --out CACHE`) is copied into a fresh output folder and
#                     `calibrate --plan PLAN --no-pictures` replays it there; every file but runs/
#                     is compared (diff -r). A replay that ran anything (not all runs from the
#                     cache) is reported, since its numbers are new DEM runs, not a replay. A
#                     difference only in "wall_seconds" lines (the invocation's own time, in
#                     validation.json) is reported as such and not counted.
#   VALIDATIONS       the same for `validate --plan PLAN` (figures included; under xvfb-run when
#                     there is no DISPLAY).
# Example (the caches on the machine where this was written):
#   CALIBRATIONS="cases/calibration/envelope_25mm.toml=/tmp/envcal/envelope_25mm" \
#     scripts/check_no_behaviour_change.sh /tmp/before/trench-simulation build/trench-simulation
# Exit status: 0 when every comparison is identical, 1 otherwise, 2 on a usage error.
set -u

if [[ $# -lt 2 ]]; then
  sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
before=$(realpath "$1")
after=$(realpath "$2")
work=${3:-$(mktemp -d /tmp/no_behaviour_change.XXXXXX)}
mkdir -p "$work"
work=$(realpath "$work")
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root" || exit 2
for exe in "$before" "$after"; do
  [[ -x $exe ]] || { echo "not an executable: $exe" >&2; exit 2; }
done

TRENCH=${TRENCH:-1}
CALIBRATIONS=${CALIBRATIONS:-}
VALIDATIONS=${VALIDATIONS:-}
status=0
xrun=()
if [[ -z ${DISPLAY:-} ]] && command -v xvfb-run >/dev/null; then xrun=(xvfb-run -a -s "-screen 0 1920x1080x24"); fi

same() {   # same LABEL A B: cmp/diff and say so
  local label=$1 a=$2 b=$3
  if [[ -d $a ]]; then
    if diff -r -x runs "$a" "$b" >"$work/$label.diff" 2>&1; then echo "IDENTICAL  $label"
    elif diff -r -x runs -I '"wall_seconds": ' "$a" "$b" >/dev/null 2>&1; then
      echo "IDENTICAL  $label, but for the invocation's wall time (\"wall_seconds\" lines, $work/$label.diff)"
    else
      echo "DIFFERENT  $label (see $work/$label.diff)"; head -20 "$work/$label.diff"; status=1; fi
  elif cmp "$a" "$b"; then echo "IDENTICAL  $label"; else echo "DIFFERENT  $label"; status=1; fi
}

if [[ $TRENCH == 1 ]]; then
  for side in before after; do
    exe=$before; [[ $side == after ]] && exe=$after
    rm -rf "$work/$side/trench"
    mkdir -p "$work/$side"
    echo "[$side] run --case cases/trench_default.toml --threads 1 ($exe)"
    "$exe" run --case cases/trench_default.toml --threads 1 --no-pictures --out "$work/$side/trench" \
      >"$work/$side/trench.log" 2>&1 || { echo "[$side] trench run failed (see $work/$side/trench.log)"; status=1; }
    grep -m1 -i "draft" "$work/$side/trench.log" | sed "s/^/[$side]   /"
  done
  for f in force.csv profiles.csv; do same "trench_$f" "$work/before/trench/$f" "$work/after/trench/$f"; done
fi

replay() {   # replay KIND PLAN CACHE
  local kind=$1 plan=$2 cache=$3 name
  name=${kind}_$(basename "$(dirname "$plan")")_$(basename "${plan%.toml}")
  if [[ ! -d $cache/runs ]]; then echo "MISSING    $name: no run cache at $cache/runs"; status=1; return; fi
  for side in before after; do
    local exe=$before out=$work/$side/$name
    [[ $side == after ]] && exe=$after
    rm -rf "$out"
    mkdir -p "$out"
    cp -a "$cache/runs" "$out/runs"
    local before_runs
    before_runs=$(ls "$out/runs" | wc -l)
    echo "[$side] $kind --plan $plan (cache: $cache, $before_runs runs)"
    if [[ $kind == calibrate ]]; then
      "$exe" calibrate --plan "$plan" --no-pictures --out "$out" >"$work/$side/$name.log" 2>&1
    else
      "${xrun[@]}" "$exe" validate --plan "$plan" --out "$out" >"$work/$side/$name.log" 2>&1
    fi
    local rc=$?
    [[ $rc == 0 ]] || echo "[$side]   exit status $rc (see $work/$side/$name.log)"
    # a run that wrote no report compared nothing (two identical refusals are no replay)
    if [[ $rc != 0 && ! -f $out/REPORT.md ]]; then
      echo "[$side]   FAILED: no REPORT.md written, nothing to compare"; status=1
    fi
    if [[ $(ls "$out/runs" | wc -l) != "$before_runs" ]]; then
      echo "[$side]   NOT A REPLAY: the cache held $before_runs runs, now $(ls "$out/runs" | wc -l)"; status=1
    fi
    grep -h -o "[0-9]* DEM runs ([0-9]* from the cache)\|[0-9]* run(s) came from the cache[^)]*" "$out/REPORT.md" 2>/dev/null |
      head -1 | sed "s/^/[$side]   /"
  done
  same "$name" "$work/before/$name" "$work/after/$name"
}

for pair in $CALIBRATIONS; do replay calibrate "${pair%%=*}" "${pair#*=}"; done
for pair in $VALIDATIONS; do replay validate "${pair%%=*}" "${pair#*=}"; done

echo "work folder: $work"
[[ $status == 0 ]] && echo "no behaviour change found" || echo "DIFFERENCES FOUND"
exit $status
