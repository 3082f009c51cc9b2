#!/usr/bin/env bash
# The DEM power curve of issue #21 (NOT RUN: hours of CPU a magnitude; the toy curve is
# tests/diagnosis/toy_power_curve.md). For each candidate effect and magnitude, R recordings are
# synthesized from the base case on bins of other seeds (trench-simulation synthesize, the truth to
# --reveal) and diagnosed (trench-simulation diagnose --ensemble K); a recording counts as found
# when exactly the hidden effect is accepted and its magnitude is within 25 % of its distance from
# neutral. No-effect recordings give the false-discovery rate. Prints one line per recording and
# a summary table.
#
#   tests/diagnosis/power_curve_dem.sh BASE.toml OUTDIR [R] [K]
#
# BASE.toml: the base case at the scale the issue asks (a field-size tool, a data zone of at least
# ten correlation lengths in each fit half). R recordings a magnitude (default 10), K runs a model
# (default 3). The magnitudes below are the issue's realistic range; edit EFFECTS to change them.
set -euo pipefail
BASE=${1:?base case}; OUT=${2:?output folder}; R=${3:-10}; K=${4:-3}
BIN=${TRENCH_BIN:-build/apps/trench-simulation}
[ -x "$BIN" ] || BIN=build/trench-simulation
EFFECTS=(
  "adhesion surface_energy 0 1 2 4"
  "hard_pan strength_factor 1 1.5 2 3"
  "patch strength_factor 1 1.5 2 3"
  "rolling_resistance factor 1 1.5 2 3"
  "recorded_speed speed_factor 1 0.85 0.9 1.15"
)
mkdir -p "$OUT"
found() {   # found DIAGNOSIS.JSON EFFECT PARAM TRUTH NONE -> 1 or 0
  python3 - "$@" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); name, param = sys.argv[2], sys.argv[3]
truth, none = float(sys.argv[4]), float(sys.argv[5])
acc = d["accepted_effects"]
ok = len(acc) == 1 and acc[0]["effect"] == name and abs(acc[0]["value"] - truth) <= 0.25 * abs(truth - none)
print(1 if ok else 0)
PY
}
for row in "${EFFECTS[@]}"; do
  read -r name param none mags <<<"$row"
  for m in $mags; do
    n=0
    for s in $(seq 1 "$R"); do
      d="$OUT/${name}_${m}_$s"
      "$BIN" synthesize --case "$BASE" --effect "$name:$param=$m" --noise-force 3 --noise-profile 1 --seed "$s" \
        --out "$d/rec" --reveal "$d/truth.json" >/dev/null
      "$BIN" diagnose --case "$BASE" --recording "$d/rec" --out "$d/diag" --ensemble "$K" --no-pictures >/dev/null
      f=$(found "$d/diag/diagnosis.json" "$name" "$param" "$m" "$none"); n=$((n + f))
      echo "$name $param=$m seed $s found $f"
    done
    echo "SUMMARY $name $param=$m found $n of $R"
  done
done
fd=0
for s in $(seq 1 "$R"); do
  d="$OUT/null_$s"
  "$BIN" synthesize --case "$BASE" --noise-force 3 --noise-profile 1 --seed "$((100 + s))" --out "$d/rec" --reveal "$d/truth.json" >/dev/null
  "$BIN" diagnose --case "$BASE" --recording "$d/rec" --out "$d/diag" --ensemble "$K" --no-pictures >/dev/null
  a=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['accepted_effects']))" "$d/diag/diagnosis.json")
  [ "$a" -gt 0 ] && fd=$((fd + 1))
done
echo "SUMMARY no effect: $fd of $R accepted an effect (false discoveries)"
