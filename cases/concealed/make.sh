#!/usr/bin/env bash
# Regenerates the concealed recordings of issue #7 (cases/concealed/rec_NN) from
# cases/diagnosis_small.toml, with their truth in tests/diagnosis/concealed/truth_NN.json (outside
# the recordings: nothing in a recording's folder names its effect). About 40 s a recording on
# one core; two at a time.
#   bash cases/concealed/make.sh [BIN]          (ONLY="02 07" remakes just those)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${1:-$root/build/trench-simulation}"
bin="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"
# Runs from the repository root with repo-relative paths: synthesize writes --case as given into
# the truth's "base_case". (Its "recording" entry is made absolute by synthesize itself,
# apps/cmd_synthesize.cpp; the committed truth files hold it repo-relative.)
cd "$root"
case_file="cases/diagnosis_small.toml"
truth="tests/diagnosis/concealed"
mkdir -p "$truth"
# NN  seed  effects (each a --effect argument; "-" for none)
specs=(
  "01 11 patch:x0=0.10,x1=0.20,strength_factor=6"
  "02 12 hard_pan:top=0.02,bottom=0.05,strength_factor=5,friction_factor=1,stiffness_factor=1"
  "03 13 adhesion:surface_energy=20"
  "04 14 rolling_resistance:factor=3"
  "05 15 stratification:contrast=0"
  "06 16 recorded_speed:speed_factor=0.8"
  "07 17 hard_pan:top=0.02,bottom=0.05,strength_factor=4,friction_factor=1,stiffness_factor=1 adhesion:surface_energy=20"
  "08 18 -"
  "09 19 -"
  "10 20 patch:x0=0.12,x1=0.20,strength_factor=0.2"
)
one() {
  local nn=$1 seed=$2; shift 2
  local args=()
  for e in "$@"; do [ "$e" = "-" ] || args+=(--effect "$e"); done
  rm -rf "cases/concealed/rec_$nn"
  "$bin" synthesize --case "$case_file" "${args[@]}" --noise-force 3 --noise-profile 1 --seed "$seed" \
    --threads 1 --out "cases/concealed/rec_$nn" --reveal "$truth/truth_$nn.json" > "$truth/.log_$nn" 2>&1 \
    || { cat "$truth/.log_$nn" >&2; return 1; }
  grep 'run: draft' "$truth/.log_$nn" | sed "s/^/rec_$nn: /"
  rm -f "$truth/.log_$nn"
}
pids=()
for s in "${specs[@]}"; do
  nn=${s%% *}
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $nn "* ]]; then continue; fi
  # shellcheck disable=SC2086
  one $s &
  pids+=($!)
  if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait
