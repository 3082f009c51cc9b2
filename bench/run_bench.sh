#!/usr/bin/env bash
# Side-by-side benchmark: this project against LIGGGHTS 3.8.0 (Debian package `liggghts`) on the
# workloads W1 and W2 of ../shared/bench/peers/README.md (100,000 particles, 5,000 timed steps
# from a settled bed), at 1 and 2 threads/ranks, alternating the two codes run by run so that
# machine drift affects both. Prints the peers' summary table and the ratios.
#
#   bash bench/run_bench.sh                 # everything (about 30-40 min on 2 cores)
#   WORK=/tmp/b NREP=3 bash bench/run_bench.sh
# Knobs: WORK (scratch folder), NREP (2), NPS ("1 2"), WORKLOADS ("W1 W2"), STEPS (5000),
#        SETTLE (15000), BIN (trench-simulation binary).
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
peers="${PEERS:-$root/../shared/bench/peers}"
BIN="${BIN:-$root/build/trench-simulation}"
WORK="${WORK:-/tmp/trench-bench}"
NREP="${NREP:-2}"
NPS="${NPS:-1 2}"
WORKLOADS="${WORKLOADS:-W1 W2}"
STEPS="${STEPS:-5000}"
SETTLE="${SETTLE:-15000}"
mkdir -p "$WORK"
RESULTS="$WORK/results.csv"
[ -f "$RESULTS" ] || echo "phase,code,workload,np,rep,steps,atoms,loop_s,ptps,maxrss_rank_kB,sumrss_kB,contacts_per_particle,neigh_builds" > "$RESULTS"
command -v liggghts >/dev/null || { echo "liggghts not installed: apt-get install -y liggghts (it pulls python3-paraview, which removes libvtk9-dev: apt-get install -y libvtk9-dev python3-vtk9 afterwards to build again; liggghts stays)" >&2; exit 2; }
[ -x "$BIN" ] || { echo "build first: bash scripts/setup.sh build" >&2; exit 2; }
export OMP_PROC_BIND=close OMP_PLACES=cores

echo "== $(date -u +%FT%TZ) host: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
echo "== trench-simulation $("$BIN" --version 2>/dev/null), LIGGGHTS $(dpkg-query -W -f '${Version}' liggghts)"

# 1. settle each code's bed once on 2 threads/ranks (as the peers' README does)
if [ ! -f "$WORK/settled_trench_w1.bin" ]; then
  echo "== settle trench-simulation ($SETTLE steps, 2 threads)"
  "$BIN" bench --workload W1 --threads 2 --settle-steps "$SETTLE" --settled "$WORK/settled_trench_w1.bin" --settle-only \
    2>&1 | grep -E "settle loop|step $SETTLE "
fi
if [ ! -f "$WORK/restart.liggghts.w1" ]; then
  echo "== settle LIGGGHTS ($SETTLE steps, 2 ranks)"
  CODES=liggghts WORK="$WORK" SETTLE_STEPS="$SETTLE" bash "$peers/run.sh" settle
fi

# 2. timed runs, alternating
for rep in $(seq 1 "$NREP"); do
  for w in $WORKLOADS; do
    for np in $NPS; do
      tag="trench.$w.np$np.r$rep"
      /usr/bin/time -f "%M %e" -o "$WORK/rss.$tag" "$BIN" bench --workload "$w" --threads "$np" --steps "$STEPS" \
        --settled "$WORK/settled_trench_w1.bin" --csv "$RESULTS" --rep "$rep" > "$WORK/out.$tag" 2>&1
      echo "   trench   $w np=$np rep=$rep  $(grep -o 'loop.*B/particle)' "$WORK/out.$tag")"
      CODES=liggghts WORK="$WORK" WORKLOADS="$w" NPS="$np" NREP=1 REP_FROM="$rep" TIMED_STEPS="$STEPS" \
        bash "$peers/run.sh" timed | grep -v '^$'
    done
  done
done

# 3. tables
echo
CODES=liggghts WORK="$WORK" bash "$peers/run.sh" summary
python3 - "$RESULTS" <<'PY'
import csv, statistics as st, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["phase"] == "timed"]
def med(code, w, np, key):
    v = [float(r[key]) for r in rows if r["code"] == code and r["workload"] == w and r["np"] == np]
    return (st.median(v), len(v)) if v else (None, 0)
print("\n| workload | threads/ranks | trench PTPS (median, runs) | LIGGGHTS PTPS (median, runs) | ratio trench/LIGGGHTS | trench B/particle | LIGGGHTS B/particle (all ranks) | memory ratio |")
print("|---|---|---|---|---|---|---|---|")
for w in ("W1", "W2"):
    for np in ("1", "2"):
        t, nt = med("trench", w, np, "ptps"); l, nl = med("liggghts", w, np, "ptps")
        if t is None or l is None: continue
        tm, _ = med("trench", w, np, "maxrss_rank_kB"); lm, _ = med("liggghts", w, np, "sumrss_kB")
        n = 100000
        print(f"| {w} | {np} | {t:.3e} ({nt}) | {l:.3e} ({nl}) | {t/l:.2f} | {tm*1024/n:.0f} | {lm*1024/n:.0f} | {tm/lm:.2f} |")
PY
