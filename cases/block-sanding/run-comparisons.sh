#!/usr/bin/env bash
# The small-variant comparisons of the sanding block against the thesis's trends (section 3.4),
# at a tenth of the thesis's loads: isotropic 6/6 against anisotropic 6/3 MPa at P0 = 1 MPa;
# P0 from 0.01 to 1.5 MPa at 5 MPa (the thesis's 0.1-15 MPa at 50 MPa); the step-rate test.
# Each run takes a few minutes on one core; the table at the end is read from the summaries.
#
#   cases/block-sanding/run-comparisons.sh [OUT]     # OUT defaults to results/block-sanding-comparisons
#
# SANDBRIDGE is the program (default: sandbridge on PATH, else build/release/apps/sandbridge).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${1:-$ROOT/results/block-sanding-comparisons}
SANDBRIDGE=${SANDBRIDGE:-$(command -v sandbridge || echo "$ROOT/build/release/apps/sandbridge")}
CASES=$ROOT/cases/block-sanding
mkdir -p "$OUT"

run() {  # name case [--set ...]
  local name=$1
  shift
  echo "running $name"
  "$SANDBRIDGE" run "$@" --output "$OUT/$name" --overwrite --quiet \
    --set "SPF/Coupling cycle/maximum iterations=10" > "$OUT/$name.log" 2>&1 ||
    { echo "$name failed, see $OUT/$name.log" >&2; exit 1; }
}

run isotropic "$CASES/block-sanding-small-isotropic.prm"
run anisotropic "$CASES/block-sanding-small.prm"
for p0 in 0.01e6 0.1e6 0.5e6 1.0e6 1.5e6; do
  run "p0-$p0" "$CASES/block-sanding-small-isotropic.prm" --set "Sanding test/Sigma H=5e6" \
    --set "Sanding test/Sigma h=5e6" --set "Sanding test/axial stress=5e6" \
    --set "SPF/Darcy flow/outer pressure=$p0"
done
run step-rate "$CASES/block-sanding-small-step-rate.prm"

python3 - "$OUT" << 'PY'
import json, os, sys
out = sys.argv[1]
print(f"{'run':14s} {'P0 [MPa]':>8s} {'grains out':>10s} {'sand [g]':>9s} {'breaks T/S':>11s} "
      f"{'R_peak dry':>10s} {'R_peak flow':>11s} {'flow share':>10s}")
for name in sorted(os.listdir(out)):
    f = os.path.join(out, name, "summary.json")
    if not os.path.exists(f):
        continue
    s = json.load(open(f))
    r = s["results"]
    p0 = float(s["parameters"]["SPF"]["Darcy flow"]["outer pressure"]) / 1e6
    w = r.get("with_flow", {})
    breaks = f"{w.get('bond_breaks_tension', 0)}/{w.get('bond_breaks_shear', 0)}"
    print(f"{name:14s} {p0:8.2f} {r['produced_grains']:10d} {1e3 * r['produced_sand_kg']:9.3f} "
          f"{breaks:>11s} {1e3 * r['dry']['plastic_radius_dem_m']:8.1f}mm "
          f"{1e3 * w.get('plastic_radius_dem_m', 0):9.1f}mm "
          f"{100 * r.get('flow', {}).get('flow_solve_fraction', 0):9.2f}%")
    for step in r.get("schedule", []):
        print(f"   step sigma {step['sigma_H_Pa'] / 1e6:.1f} MPa, P0 {step['outer_pressure_Pa'] / 1e6:.1f} "
              f"MPa: {1e3 * step['produced_sand_kg']:.3f} g, ended by {step['ended']}")
PY
