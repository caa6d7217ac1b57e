#!/usr/bin/env bash
# Prints the Mariner's maneuvering measures (README table) at h = 0.1 s and 0.01 s, RK4,
# from the trimmed approach: 35 and 20 deg turning circles to both sides, 10/10 and
# 20/20 zig-zags (first rudder to starboard).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
pmm=target/release/pmm
model=fixtures/mariner/mariner.coefficients.json
tmp=$(mktemp -d)
echo "| maneuver | h [s] | advance [m] | transfer [m] | tactical diameter [m] | turning diameter [m] | drift [deg] | U/U0 | time to 90° [s] |"
echo "|---|---|---|---|---|---|---|---|---|"
for rudder in 35 20; do
  for side in starboard port; do
    for h in 0.1 0.01; do
      "$pmm" simulate "$model" --maneuver turning --rudder "$rudder" --side "$side" --integrator rk4 --step "$h" --duration 1200 --out "$tmp" >/dev/null 2>&1
      python3 - "$tmp/metrics.json" "$rudder° $side" "$h" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
f = lambda k, d=1: f"{m[k]:.{d}f}" if m.get(k) is not None else "—"
print(f"| turning {sys.argv[2]} | {sys.argv[3]} | {f('advance_m')} | {f('transfer_m')} | {f('tactical_diameter_m')} | {f('turning_diameter_m')} | {f('drift_deg', 2)} | {f('speed_ratio', 3)} | {f('time_90_s')} |")
PY
    done
  done
done
echo
echo "| zig-zag | h [s] | first overshoot [deg] | second overshoot [deg] | initial turning time [s] | track to first check [m] |"
echo "|---|---|---|---|---|---|"
for zz in 10 20; do
  for h in 0.1 0.01; do
    "$pmm" simulate "$model" --maneuver zigzag --rudder "$zz" --heading "$zz" --integrator rk4 --step "$h" --duration 600 --out "$tmp" >/dev/null 2>&1
    python3 - "$tmp/metrics.json" "$zz/$zz" "$h" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
f = lambda k, d=2: f"{m[k]:.{d}f}" if m.get(k) is not None else "—"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {f('overshoot1_deg')} | {f('overshoot2_deg')} | {f('initial_turning_time_s')} | {f('track_at_first_check_m', 1)} |")
PY
  done
done
rm -rf "$tmp"
