#!/usr/bin/env bash
# Benchmark: wall time of a full nine-variable guard optimisation (thesis eq 2.41, 50 km/h,
# the three Table 3.3 constraint sets) for each gradient backend.
#
# usage: bench/optim/bench_optimize.sh [BUILD_DIR=build] [REPEATS=3] [SOLVERS="nlopt_slsqp ipopt"]
#
# Prints, per constraint set and solver, the median of the solver's own wall time (JSON
# wall_time_s: phase I, the solve and any restart — every model run and the backend, no process
# start-up), the model runs, the mean time per model run, the iterations, the objective U, the
# status and whether the optimum meets the constraints. Run on an otherwise idle machine;
# Release build. To compare two builds under the same load, run them alternately, e.g.
#   for b in ../main/build build; do bench/optim/bench_optimize.sh $b 3; done
set -euo pipefail
BUILD=${1:-build}
REPEATS=${2:-3}
SOLVERS=${3:-"nlopt_slsqp ipopt"}
EXE="$BUILD/bin/underride"
[ -x "$EXE" ] || { echo "no $EXE: build the underride_cli target first" >&2; exit 2; }
printf "%-12s %-18s %10s %10s %10s %8s %12s %-15s %s\n" "set" "solver" "median_s" "runs" "ms/run" "iters" "objective" "status" "feasible"
for q in 0.1,1.0 0.15,0.75 0.2,0.5; do
  for s in $SOLVERS; do
    times=()
    for ((i = 0; i < REPEATS; i++)); do
      out=$("$EXE" optimize --preset thesis-arbitrary --constraints "$q" --solver "$s" --json --quiet)
      times+=("$(printf '%s' "$out" | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["wall_time_s"], d["evaluations"], d["objective"], d["status"], d.get("iterations", 0), d.get("feasible", "?"))')")
    done
    printf '%s\n' "${times[@]}" | sort -n | awk -v q="$q" -v s="$s" -v n="$REPEATS" '
      { t[NR] = $1; e[NR] = $2; f[NR] = $3; st[NR] = $4; it[NR] = $5; fe[NR] = $6 }
      END { m = int((n + 1) / 2); printf "%-12s %-18s %10.3f %10d %10.2f %8d %12.5f %-15s %s\n", q, s, t[m], e[m], 1000 * t[m] / e[m], it[m], f[m], st[m], fe[m] }'
  done
done
