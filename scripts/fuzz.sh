#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ (nightly toolchain and cargo-fuzz needed:
# `cargo install cargo-fuzz`) for RUNS executions each, or SECONDS at most, seeded with
# the bundled fixtures; prints one line per target: executions, seconds, result.
# Usage: scripts/fuzz.sh [RUNS] [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/../fuzz"
runs=${1:-1000000}
secs=${2:-3600}
shift $(( $# > 2 ? 2 : $# )) || true
targets=${*:-coefficients manifest record free_running}
mkdir -p corpus/{record,manifest,coefficients}
# The record target's first byte picks the format of pmm's list (modulo its length): every
# record file of the fixtures, behind each of the first 16 bytes, whatever format it is.
python3 - <<'PY'
import glob, os
files = sorted(set(glob.glob("../fixtures/osv-bare/*.csv") + glob.glob("../fixtures/formats/**/*.*", recursive=True)
                   + glob.glob("../fixtures/tank-pmm/*.tdms") + glob.glob("../fixtures/tank-pmm/bad/*.tdms")
                   + glob.glob("../fixtures/tank-pmm/*.mat")))
for f in files:
    if f.endswith(".json") or os.path.getsize(f) > 1 << 20:
        continue
    data = open(f, "rb").read()
    for k in range(16):
        name = f.replace("../fixtures/", "").replace("/", "_")
        open(f"corpus/record/{k:02d}-{name}", "wb").write(bytes([k]) + data)
PY
cp ../fixtures/osv-bare/campaign.json corpus/manifest/bare.json
cp ../fixtures/osv-both/campaign.json corpus/manifest/both.json
cp ../fixtures/formats/tank-totals/campaign.json corpus/manifest/tank.json
cp ../fixtures/osv-sim/*.json ../fixtures/mariner/*.json corpus/coefficients/
# One file that can crab (bare hull, azimuth thrusters, low-speed hull, bow thruster).
python3 - <<'PY'
import json
d = "../fixtures/osv-sim/"
f = json.load(open(d + "hull-bare.coefficients.json"))
f["azimuth_thrusters"] = json.load(open(d + "thrusters.coefficients.json"))["azimuth_thrusters"]
f["low_speed"] = json.load(open(d + "low-speed.coefficients.json"))["low_speed"]
f["tunnel_thrusters"] = [{"name": "bow", "x_m": 30.0, "diameter_m": 1.93, "rate_hz": 5.2917,
                          "thrust_ratio": 0.68, "kt_line": [-0.6, 0.98826]}]
json.dump(f, open("corpus/coefficients/crab.json", "w"), indent=1)
PY
export TMPDIR=${TMPDIR:-/dev/shm}
for t in $targets; do
  log=$(mktemp)
  start=$(date +%s)
  if cargo +nightly fuzz run "$t" -O -- -runs="$runs" -max_total_time="$secs" \
      -max_len=4096 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 >"$log" 2>&1; then
    result="no panic, hang or non-finite output"
  else
    result="FAILED (see fuzz/artifacts/$t and $log)"
  fi
  done_line=$(grep -E "^Done [0-9]+ runs" "$log" | tail -1 || true)
  echo "$t: ${done_line:-no Done line} ($(( $(date +%s) - start )) s): $result"
done
