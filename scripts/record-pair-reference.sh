#!/bin/bash
# Records tests/app/data/pair_strength_reference.csv: the pair test (configs/pair_strength.toml)
# on the explicit path and on the quasi-static path with Newton and with KINSOL, at theta 90 and
# 60 degrees, mu 0 and 0.3, as ValidationRecorded/PairReference runs them. Run it only for a
# change meant to move these figures, and state the change with the old and new values.
#   bash scripts/record-pair-reference.sh [build/tangle]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tangle="${1:-$root/build/tangle}"
out="$root/tests/app/data/pair_strength_reference.csv"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# kind nonlinear theta mu normal_stiffness, in the file's order
cases=(
  "explicit newton 90 0 100000" "explicit newton 90 0.3 100000" "explicit newton 60 0 100000" "explicit newton 60 0.3 1e+06"
  "quasistatic newton 90 0 100000" "quasistatic newton 90 0.3 100000" "quasistatic newton 60 0 100000" "quasistatic newton 60 0.3 1e+06"
  "quasistatic kinsol 90 0 100000" "quasistatic kinsol 90 0.3 100000" "quasistatic kinsol 60 0 100000" "quasistatic kinsol 60 0.3 1e+06"
)
echo "kind,nonlinear,theta_deg,mu,normal_stiffness,strength_N,u_at_peak_over_l,first_snap_force_N,snaps,work" > "$work/reference.csv"
for c in "${cases[@]}"; do
  read -r kind nonlinear theta mu kn <<< "$c"
  dir="$work/$kind-$nonlinear-$theta-$mu"
  sets=(--set output.vtk=false --set output.plots=false --set "solver.kind=\"$kind\"" --set "shapes.staple.theta=$theta"
        --set "contact.friction=$mu" --set "contact.normal_stiffness=$kn")
  [ "$kind" = quasistatic ] && sets+=(--set "solver.nonlinear=\"$nonlinear\"")
  "$tangle" run "$root/configs/pair_strength.toml" "${sets[@]}" --out "$dir" > "$dir.log" 2>&1 ||
    { echo "case '$c' failed: see $dir.log" >&2; cat "$dir.log" >&2; exit 1; }
  work_column=$([ "$kind" = explicit ] && echo steps || echo iterations)
  awk -F, -v lead="$kind,$nonlinear,$theta,$mu,$kn" -v wc="$work_column" '
    NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
    NR == 2 { printf "%s,%.10g,%.10g,%.10g,%d,%d\n", lead, $col["strength_N"], $col["u_at_peak_over_l"],
              $col["first_snap_force_N"], $col["snaps"], $col[wc] }' "$dir/pair_summary.csv" >> "$work/reference.csv"
  echo "recorded $c"
done
mv "$work/reference.csv" "$out"
echo "wrote $out"
