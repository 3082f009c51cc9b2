#!/usr/bin/env bash
# Profiles a trench run with perf (Debian's linux-perf; software cpu-clock samples, since these
# virtual machines expose no hardware counters) and prints the flat profile and the stage timers.
#   bash bench/profile.sh [CASE] [THREADS] [SECONDS]
# CASE defaults to the embedded default case; SECONDS > 0 stops the run after that many seconds
# (enough for a profile of a long case, e.g. the 10 mm field bin's preparation).
# Output: out/profile/<name>/{perf.data,flat.txt,summary.json}; `perf annotate -i .../perf.data -s SYMBOL`
# shows the hot instructions of one function.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${TRENCH_BIN:-$root/build/trench-simulation}"
case_file="${1:-}"
threads="${2:-2}"
seconds="${3:-0}"
command -v perf >/dev/null || { echo "profile: perf not found (apt-get install linux-perf)" >&2; exit 2; }
name="$(basename "${case_file:-default}" .toml)_t${threads}"
out="$root/out/profile/$name"
rm -rf "$out"; mkdir -p "$out"
args=(run --out "$out/run" --threads "$threads" --no-pictures)
[ -n "$case_file" ] && args+=(--case "$case_file")
run=(perf record -e cpu-clock -F 999 -o "$out/perf.data" -- "$bin" "${args[@]}")
if [ "$seconds" != 0 ]; then
  timeout --signal=INT "$seconds" "${run[@]}" || true
else
  "${run[@]}"
fi
perf report -i "$out/perf.data" --stdio --no-children --sort symbol --percent-limit 0.5 -g none 2>/dev/null \
  | grep -v '^#' | grep -v '^$' | sed -E 's/[[:space:]]+-[[:space:]]+-[[:space:]]*$//; s/[[:space:]]+$//' | head -40 \
  | tee "$out/flat.txt"
if [ -f "$out/run/summary.json" ]; then
  cp "$out/run/summary.json" "$out/summary.json"
  python3 - "$out/summary.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
s = j["simulation"]
print("steps", j["steps"], "dt", j["dt"], "wall_s", round(j["wall_seconds"], 1), "dt set by:", s.get("dt_set_by"))
print("stage seconds:", {k: round(v, 2) for k, v in s["stage_seconds"].items()})
PY
fi
