#!/usr/bin/env bash
# The turning circles of Fig. 6.27-6.31 / Tab. 6.14-6.15 with the OSV fixture: hull with
# the tunnel propeller working + two azimuth thruster devices, 5 minutes from a straight
# run at U0. Prints docs/devices.md's Markdown table (whose <!-- figures: --> comments run
# the same commands in a test); run from the repository root after a release build.
set -euo pipefail
pmm=${PMM:-target/release/pmm}
H="fixtures/osv-sim/hull.coefficients.json fixtures/osv-sim/thrusters.coefficients.json"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| case | advance/L | tactical D/L | turning D/L | β end [°] | U/U0 | r′ = rL/U | cross-flow [m/s] | effective angle [°] |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
run() {
  label=$1; shift
  $pmm simulate $H --no-trim --duration 300 --side starboard --out "$tmp/r" "$@" >/dev/null 2>&1
  python3 - "$label" "$tmp/r" <<'PY'
import json, math, sys
label, d = sys.argv[1], sys.argv[2]
m = json.load(open(d + "/metrics.json"))
th = [t for t in m.get("thrusters", []) if t["mode"] != "off"][0]["end"]
f = lambda x: "–" if x is None else f"{x:.3f}"
eff = math.degrees(th["effective"]) + 0.0
print(f"| {label} | {f(m['advance_l'])} | {f(m['tactical_diameter_l'])} | {m['turning_diameter_l']:.3f} | {m['drift_deg']:.2f} | "
      f"{m['speed_ratio']:.3f} | {m['r_prime']:.3f} | {abs(th['crossflow']):.3f} | {abs(eff) if abs(eff) < 5e-3 else eff:.2f} |")
PY
}
for d in 0 15 30; do run "both at $([ "$d" = 0 ] || echo −)$d°, corrector" --rudder $d; done
run "both at 0°, no corrector" --rudder 0 --no-corrector
for d in 0 15 30; do run "both at $([ "$d" = 0 ] || echo −)$d°, corrector, cross-flow 0.45/0.75" --rudder $d --crossflow 0.45,0.75; done
run "both at 0°, corrector, cross-flow 1/1" --rudder 0 --crossflow 1,1
run "port alone at −60°, starboard off" --rudder 60 --max-rudder 60 --thruster starboard=off
run "port alone at −60°, starboard off, cross-flow 0.45/0.75" --rudder 60 --max-rudder 60 --thruster starboard=off --crossflow 0.45,0.75
run "port at −60°, starboard stuck at 0°" --rudder 60 --max-rudder 60 --thruster starboard=fixed:0
