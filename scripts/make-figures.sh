#!/usr/bin/env bash
# Regenerates every picture the README shows, from the bundled fixtures, with the
# current build (cargo build --release first, or set PMM=path/to/pmm). Needs Chromium
# for the report screenshot. Usage: scripts/make-figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PMM=${PMM:-target/release/pmm}
[ -x "$PMM" ] || cargo build --release --quiet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p docs/figures

# The report of the README's first command (exit 4: the bare configuration diverges).
"$PMM" run fixtures/osv-both/campaign.json --with fixtures/osv-sim/thrusters.coefficients.json \
  --rudder 30 --side starboard --no-trim --duration 300 --out "$tmp/run" >/dev/null 2>&1 || true
chromium --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir="$tmp/profile" \
  --screenshot="$PWD/docs/report.png" --window-size=1200,1600 "file://$tmp/run/report.html" >/dev/null 2>&1

# Fit and polynomial plots of the realistic tunnel-propeller campaign.
"$PMM" plot fixtures/osv-tunnel/realistic/campaign.json --out "$tmp/plots" >/dev/null 2>&1
cp "$tmp/plots/tunnel-yaw-U2-fit.png" docs/tunnel-yaw-fit-realistic.png
cp "$tmp/plots/tunnel-sway-U2-polynomial.png" docs/tunnel-sway-polynomial-realistic.png

# The Mariner's 35° turning circle to starboard.
"$PMM" simulate fixtures/mariner/mariner.coefficients.json --rudder 35 --side starboard \
  --duration 600 --out "$tmp/mariner" >/dev/null 2>&1
cp "$tmp/mariner/track.png" docs/mariner-turning-35-starboard.png
cp "$tmp/mariner/histories.png" docs/mariner-turning-35-starboard-histories.png

# The bow thruster as a device, switched on at 120 s.
"$PMM" identify fixtures/osv-both/campaign.json --out "$tmp/id" >/dev/null 2>&1
"$PMM" compare "$tmp/id/bare.coefficients.json" "$tmp/id/tunnel.coefficients.json" --out "$tmp/cmp" >/dev/null 2>&1
"$PMM" thruster tunnel --diameter 1.93 --rate 5.2917 --lambda 0.68 --kt-line -0.6,0.98826 --x 30 \
  --ship "$tmp/id/bare.coefficients.json" --increment "$tmp/cmp/increment.coefficients.json" \
  --out "$tmp/bow.coefficients.json" >/dev/null 2>&1
"$PMM" simulate "$tmp/id/bare.coefficients.json" "$tmp/bow.coefficients.json" \
  fixtures/osv-sim/thrusters.coefficients.json --mass 4798242.57 --izz 1.66e9 --rudder 0 --no-trim \
  --duration 300 --tunnel bow=off --tunnel bow=1@120 --out "$tmp/bow-on" >/dev/null 2>&1
cp "$tmp/bow-on/histories.png" docs/figures/bow-thruster-on-at-120s-histories.png
cp "$tmp/bow-on/track.png" docs/figures/bow-thruster-on-at-120s-track.png
# The crab: the OSV at rest pushed to starboard by its azimuth thrusters abeam, the bow
# thruster (bollard force, 30 m forward) holding the heading, on the low-speed hull.
"$PMM" thruster tunnel --diameter 1.93 --rate 5.2917 --lambda 0.68 --kt-line -0.6,0.98826 --x 30 \
  --ship fixtures/osv-sim/hull-bare.coefficients.json --out "$tmp/bow-bollard.coefficients.json" >/dev/null 2>&1
"$PMM" simulate fixtures/osv-sim/hull-bare.coefficients.json "$tmp/bow-bollard.coefficients.json" \
  fixtures/osv-sim/thrusters.coefficients.json fixtures/osv-sim/low-speed.coefficients.json \
  --maneuver crab --side starboard --duration 300 --out "$tmp/crab" >/dev/null 2>&1
cp "$tmp/crab/histories.png" docs/figures/osv-crab-starboard-histories.png
cp "$tmp/crab/track.png" docs/figures/osv-crab-starboard-track.png
# Maneuver uncertainty of the OSV reference turn, identified from the realistic
# tunnel-propeller campaign (1 % noise): 1000 derivative sets from its covariance.
"$PMM" identify fixtures/osv-tunnel/realistic/campaign.json --out "$tmp/real" >/dev/null 2>&1
"$PMM" uncertainty "$tmp/real/tunnel.coefficients.json" fixtures/osv-sim/thrusters.coefficients.json \
  --rudder 30 --side starboard --no-trim --duration 300 --samples 1000 --seed 1 --out "$tmp/unc" >/dev/null 2>&1
for f in track histories histograms variance; do
  cp "$tmp/unc/uncertainty-$f.png" "docs/figures/osv-uncertainty-$f.png"
done
# The HSVA 20°/5° zig-zag of the KVLCC2 beside the blind model on the same rudder.
"$PMM" simulate fixtures/kvlcc2/full-scale.coefficients.json --maneuver zigzag --rudder 20 --heading 5 \
  --step 0.5 --measured ../shared/reference/kvlcc2/hsva-free-zigzag-20-05.dat --measured-scale 45.714 \
  --out "$tmp/hsva" >/dev/null 2>&1
cp "$tmp/hsva/measured-histories.png" docs/figures/kvlcc2-hsva-zigzag-20-05-histories.png
# The same record beside the identified MMG model (the maneuver taken from the record).
"$PMM" simulate fixtures/kvlcc2/mmg.coefficients.json --step 0.5 \
  --measured ../shared/reference/kvlcc2/hsva-free-zigzag-20-05.dat --measured-scale 45.714 \
  --out "$tmp/hsva-mmg" >/dev/null 2>&1
cp "$tmp/hsva-mmg/measured-histories.png" docs/figures/kvlcc2-mmg-hsva-zigzag-20-05-histories.png
# The plan of a campaign that covers the OSV's 30° turn, checked against the bundled one.
"$PMM" plan fixtures/plan/osv-tunnel.plan.json --check fixtures/osv-tunnel/campaign.json \
  --out "$tmp/plan" >/dev/null 2>&1
cp "$tmp/plan/plan-envelope.png" docs/figures/plan-osv-envelope.png
echo "wrote docs/report.png, docs/*.png and docs/figures/*.png"
