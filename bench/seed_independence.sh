#!/usr/bin/env bash
# Are packings at nearby seeds independent? The angle-of-repose calibration's centre point
# (rolling friction 0.16, soil-steel friction 0.4, surface energy 5.5 J/m^2, cases/lab/aor_25mm.toml)
# at the seeds calibrate gives it: 13, 14, 15 (design runs of one replicate, consecutive seeds)
# + 10000 r for 6 replicates r; 18 runs, ~12 s each, two at a time. Prints a two-way ANOVA: with
# independent packings the replicate (row) effect is noise, F ~ 1 on 5 and 10 degrees of freedom
# (F > 3.33 at p < 0.05).
#   bash bench/seed_independence.sh [BIN] [WORKDIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/build/trench-simulation}"
work="${2:-$(mktemp -d)}"
mkdir -p "$work"
for r in 0 1 2 3 4 5; do
  for i in 13 14 15; do
    s=$((i + 10000 * r))
    sed "s/^seed = 1$/seed = $s/" "$root/cases/lab/aor_25mm.toml" > "$work/c_$s.toml"
    printf '\n[lab.soil]\nrolling_friction = 0.16\nsteel_static_friction = 0.4\nsurface_energy = 5.5\n' >> "$work/c_$s.toml"
  done
done
ls "$work"/c_*.toml | xargs -P 2 -I{} sh -c 'n=$(basename {} .toml); "$0" lab aor --case {} --out "$1/o_$n" --no-pictures > "$1/l_$n.txt" 2>&1' "$bin" "$work"
python3 - "$work" <<'PY'
import re, statistics as st, sys
w = sys.argv[1]
y = {}
for r in range(6):
    for i in (13, 14, 15):
        t = open(f"{w}/l_c_{i + 10000 * r}.txt").read()
        y[(r, i)] = float(re.search(r"angle of repose ([\d.]+)", t).group(1))
R, C, runs = 6, 3, (13, 14, 15)
g = st.mean(y.values())
rm = {a: st.mean(y[(a, b)] for b in runs) for a in range(R)}
cm = {b: st.mean(y[(a, b)] for a in range(R)) for b in runs}
msr = C * sum((rm[a] - g) ** 2 for a in range(R)) / (R - 1)
mse = sum((y[(a, b)] - rm[a] - cm[b] + g) ** 2 for a in range(R) for b in runs) / ((R - 1) * (C - 1))
print(f"18 runs: mean {g:.2f} deg, sd {st.stdev(y.values()):.2f}; replicate effect F = {msr / mse:.2f} "
      f"(5, 10 dof; 3.33 at p = 0.05), mean squares {msr:.2f} / {mse:.2f}")
for a in range(R):
    print(f"  replicate {a + 1}: " + ", ".join(f"{y[(a, b)]:.2f}" for b in runs))
PY
