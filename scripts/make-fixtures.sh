#!/usr/bin/env bash
# Regenerates fixtures/osv-bare and fixtures/osv-tunnel from the thesis's tables:
# the OSV at Fn 0.074 (U = 2 m/s, L = 74.4 m, rho = 1025) with the Tab. 6.2 / 6.3
# derivatives, run through the virtual PMM at the Tab. 6.1 motions (omega' = 2).
#   <fixture>/truth.coefficients.json   the derivatives the records were made from
#   <fixture>/campaign.json + *.csv     noise-free: 128 samples per period, 2 periods
#   <fixture>/realistic/...             1 % noise, 2 % ripple at 1.05 Hz, a start-up
#                                       transient, kN, solver-frame moments, 3 periods
# usage: scripts/make-fixtures.sh   (from the repository root, ../shared beside it)
set -euo pipefail
cd "$(dirname "$0")/.."
ref=../shared/reference
cargo build --release --quiet
pmm=target/release/pmm
for pair in "bare:bare_hull:osv-bare:OSV bare hull, Fn 0.074" "tunnel:tunnel_propeller:osv-tunnel:OSV with working tunnel propeller, Fn 0.074"; do
  IFS=: read -r config column dir name <<<"$pair"
  out=fixtures/$dir
  rm -rf "$out"
  mkdir -p "$out"
  python3 scripts/truth_from_table.py "$ref/osv-derivatives.csv" "$column" "$name" "$out/truth.coefficients.json"
  "$pmm" synth "$out/truth.coefficients.json" --plan "$ref/osv-pmm-motions.csv" --speed 2 \
    --config "$config" --name "$name" --samples-per-period 128 --periods 2 --out "$out"
  "$pmm" synth "$out/truth.coefficients.json" --plan "$ref/osv-pmm-motions.csv" --speed 2 \
    --config "$config" --name "$name (realistic record)" --step 0.2 --periods 3 \
    --noise 0.01 --seed 7 --ripple 1.05,0.02 --transient 0.2,30 --kn --solver-frame \
    --columns "time [s],Fx,Fy,Mz" --digits 8 --out "$out/realistic"
done
# Three speeds (Tab. 6.1, with "Coupled 2" at 4 m/s corrected to v = -0.80 m/s,
# r = 0.92 deg/s) and three sway amplitudes at 2 m/s; the bare hull with surge couplings
# whose per-speed nondimensional values change with speed by known amounts.
mkdir -p fixtures/osv-both
out=fixtures/osv-speeds
find "$out" -mindepth 1 ! -name plan.csv -delete
python3 scripts/truth_from_table.py "$ref/osv-derivatives.csv" bare_hull "OSV bare hull, 2-4 m/s, with surge couplings" "$out/truth.coefficients.json" --coupling
"$pmm" synth "$out/truth.coefficients.json" --plan "$out/plan.csv" --config bare \
  --samples-per-period 96 --periods 2 --out "$out"
# Both configurations in one campaign (the records of the two noise-free fixtures).
python3 - <<'PY'
import json
out = {"name": "OSV without and with a working tunnel propeller, Fn 0.074", "allow_outside_paths": True, "reference_speed": 2.0, "runs": []}
for d in ["osv-bare", "osv-tunnel"]:
    m = json.load(open(f"fixtures/{d}/campaign.json"))
    out["ship"] = m["ship"]
    for r in m["runs"]:
        out["runs"].append(dict(r, file=f"../{d}/" + r["file"]))
json.dump(out, open("fixtures/osv-both/campaign.json", "w"), indent=2)
PY
du -sh fixtures/*
