#!/usr/bin/env bash
# The speed race on identical work: a scene run by tangle's explicit path and by LAMMPS on the
# deck `tangle export-lammps` writes for it (same atoms, bonds, contacts, steps and time step),
# on 1 and 2 threads each (tangle: OpenMP threads; LAMMPS: MPI ranks). Each process is timed
# whole, setup and output included, and its step count read from its log (tangle's "N steps"
# line, LAMMPS's "Loop time ... for N steps"). Prints ns per sphere-step for both and their
# ratio. With --repeat N the two programs run alternately N times and each keeps its fastest
# run, which filters out a shared machine's slow spells. Not part of the test suite.
#
#   scripts/bench-lammps.sh [--lmp PATH] [--threads "1 2"] [--repeat N] [--out DIR] [SCENE.toml]
#                           [--from STATE] [--set KEY=VALUE ...]
#
# Without a scene: the default pair test pulled to u/l = 0.2 with the release switched off, so
# both programs make the same steps. A bundle scene needs --from DIR/clawed.state: both pull that
# pile (set bundle_test.failure_strain above max_strain, so that tangle pulls to max_strain as
# LAMMPS does).
# Needs build/tangle and a LAMMPS with BPM and GRANULAR (`lmp` on PATH, or --lmp), and mpirun
# for more than one rank.
set -euo pipefail

root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
tangle="$root/build/tangle"
lmp=$(command -v lmp || true)
threads="1 2"
repeat=1
out=/tmp/tangle-bench-lammps
scene=()
sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --lmp) lmp="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    --from) sets+=(--from "$2"); shift 2 ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    -*) echo "bench-lammps: unknown argument '$1'" >&2; exit 2 ;;
    *) scene=("$1"); shift ;;
  esac
done
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "bench-lammps: --repeat needs a positive count, not '$repeat'" >&2; exit 2; }
[ -x "$tangle" ] || { echo "bench-lammps: no $tangle; build first" >&2; exit 2; }
[ -n "$lmp" ] && [ -x "$lmp" ] || { echo "bench-lammps: no LAMMPS binary (give --lmp PATH)" >&2; exit 2; }
if [ ${#scene[@]} -eq 0 ]; then
  sets+=(--set pair_test.max_extension=0.2 --set pair_test.release_extension=10)
fi
sets+=(--set output.vtk=false --set output.plots=false)

rm -rf "$out"
mkdir -p "$out"
"$tangle" export-lammps "${scene[@]}" "${sets[@]}" --out "$out/deck" > "$out/export.txt"
spheres=$(awk '$2 == "atoms" {print $1; exit}' "$out/deck/tangle.data")

# Seconds since START, or BEST when that was faster (BEST empty on the first run).
fastest() {
  awk -v a="$1" -v b="$(date +%s.%N)" -v best="$2" \
    'BEGIN {w = b - a; if (best != "" && best + 0 < w) w = best; printf "%.3f", w}'
}

printf '%-8s %-10s %12s %10s %18s\n' threads program steps "wall [s]" "ns / sphere-step"
for t in $threads; do
  if [ "$t" = 1 ]; then runner=("$lmp"); else runner=(mpirun --allow-run-as-root --oversubscribe -np "$t" "$lmp"); fi
  t_wall=""
  l_wall=""
  for ((r = 1; r <= repeat; ++r)); do
    rm -rf "$out/tangle_$t"
    start=$(date +%s.%N)
    OMP_NUM_THREADS=$t "$tangle" run "${scene[@]}" "${sets[@]}" --out "$out/tangle_$t" > "$out/tangle_$t.txt" 2>&1
    t_wall=$(fastest "$start" "$t_wall")
    start=$(date +%s.%N)
    (cd "$out/deck" && OMP_NUM_THREADS=1 "${runner[@]}" -in in.tangle -log "log_$t.lammps" > "console_$t.txt" 2>&1)
    l_wall=$(fastest "$start" "$l_wall")
  done
  t_steps=$(sed -n 's/^\([0-9]*\) steps[ ;].*/\1/p' "$out/tangle_$t/run.log" | tail -1)
  l_steps=$(sed -n 's/^Loop time of [0-9.e+-]* on [0-9]* procs for \([0-9]*\) steps.*/\1/p' "$out/deck/log_$t.lammps" | tail -1)
  t_ns=$(awk -v w="$t_wall" -v n="$t_steps" -v s="$spheres" 'BEGIN {printf "%.1f", w * 1e9 / (n * s)}')
  l_ns=$(awk -v w="$l_wall" -v n="$l_steps" -v s="$spheres" 'BEGIN {printf "%.1f", w * 1e9 / (n * s)}')
  printf '%-8s %-10s %12s %10s %18s\n' "$t" tangle "$t_steps" "$t_wall" "$t_ns"
  printf '%-8s %-10s %12s %10s %18s\n' "$t" lammps "$l_steps" "$l_wall" "$l_ns"
  awk -v a="$t_ns" -v b="$l_ns" -v t="$t" 'BEGIN {printf "threads %s: tangle / LAMMPS cost per sphere-step = %.2f\n", t, a / b}'
done
echo "bench-lammps: $spheres spheres; logs in $out"
