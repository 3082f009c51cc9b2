#!/bin/bash
# `calibrate` under mpirun gives what it gives on one machine (issue #5 §3): the same tiny plan
# (tests/apps/calibrate_mpi/) run with child processes and with `mpirun -np 3` (rank 0 and two
# worker ranks), each in a fresh folder (no shared cache); the design responses, the fit and the
# verified solution must agree exactly (--no-pictures: without an X display only the one-machine run could re-run itself under xvfb-run). Usage: test_calibrate_mpi.sh EXE SOURCE_DIR WORK_DIR
set -euo pipefail
exe="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
plan="$src/tests/apps/calibrate_mpi/plan.toml"
"$exe" calibrate --plan "$plan" --out "$work/one" --workers 2 --no-pictures 2> "$work/one.log" || { cat "$work/one.log"; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mpirun --oversubscribe -np 3 "$exe" calibrate --plan "$plan" --out "$work/mpi" --no-pictures 2> "$work/mpi.log" || { cat "$work/mpi.log"; exit 1; }
grep -q "on 2 MPI worker rank(s)" "$work/mpi.log" || { echo "mpirun did not use the MPI path"; cat "$work/mpi.log"; exit 1; }
grep -q "rank 2" "$work/mpi.log" || { echo "rank 2 ran no job"; cat "$work/mpi.log"; exit 1; }
# design.csv without the wall-time column (2 factors: run, replicate, 2 coded, 2 natural, response,
# cached, wall_s, run_dir); the other outputs must be byte for byte the same
cut -d, -f1-8,10 "$work/one/design.csv" > "$work/one.csv"
cut -d, -f1-8,10 "$work/mpi/design.csv" > "$work/mpi.csv"
diff "$work/one.csv" "$work/mpi.csv" || { echo "design responses differ"; exit 1; }
for f in calibration.json parameters.toml REPORT.md; do
  diff "$work/one/$f" "$work/mpi/$f" || { echo "$f differs"; exit 1; }
done
[ "$(wc -l < "$work/one.csv")" -eq 10 ] || { echo "expected 9 design rows"; exit 1; }
echo "calibrate under mpirun -np 3 = on one machine: 9 design runs and 1 verification, outputs identical"
cat "$work/one.csv"
