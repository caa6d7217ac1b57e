#!/usr/bin/env bash
# Honest figures (issue 27): prints, for the machine it runs on, the whole-process
# timings of the work users wait for (medians of RUNS runs of /usr/bin/time, after one
# warm-up), `pmm identify` as a ratio against a bare python-polars read_csv of the same
# files in the same run (the two alternating, 2 x RUNS each), and then the criterion
# benchmarks.
#
#   scripts/bench.sh            # everything (about 15 minutes on 2 cores)
#   RUNS=3 SKIP_CRITERION=1 scripts/bench.sh
#
# Needs python3 with polars (notebooks/requirements.txt) and /usr/bin/time (Debian: time).
# Run it with nothing else running: the figures are the machine's, not the code's alone.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-5}
WORK=${WORK:-target/bench-work}
PMM=target/release/pmm
mkdir -p "$WORK"

echo "# pmm bench: $(date -u +%Y-%m-%d), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "# commit $(git rev-parse --short HEAD)$(git diff --quiet || echo ' (with local changes)')"
cargo build --release --locked --quiet

# median of the wall times (s) of RUNS runs of a command; the last run's peak memory.
median() {
  local f i
  f=$(mktemp)
  "$@" >/dev/null 2>&1 || { echo "FAILED: $*" >&2; exit 1; }
  for ((i = 0; i < RUNS; i++)); do
    /usr/bin/time -f "%e %M" -a -o "$f" "$@" >/dev/null 2>&1
  done
  sort -n "$f" | awk -v n="$RUNS" '{t[NR]=$1; m[NR]=$2} END {k=int((n+1)/2); printf "%.2f s (peak %d MB)", t[k], m[k]/1024}'
  rm -f "$f"
}

# The identify campaign: the OSV truth at 4 speeds, surge, sway at 3 amplitudes, yaw at
# 2, two sway-yaw (32 runs), 4 periods of 20,000 samples each: 2.56 M rows.
CAMPAIGN="$WORK/identify-32"
if [ ! -f "$CAMPAIGN/campaign.json" ]; then
  PLAN="$WORK/plan-32.csv"
  echo "test,speed_ms,u_amp_ms,v_amp_ms,r_amp_degps,x_amp_m,y_amp_m,psi_amp_deg" >"$PLAN"
  for u in 1.5 2 3 4; do
    awk -v u="$u" 'BEGIN {
      printf "surge,%s,%g,0,0,3.72,0,0\n", u, 0.1 * u
      printf "sway,%s,0,%g,0,0,13.02,0\n", u, 0.175 * u
      printf "sway-b,%s,0,%g,0,0,13.02,0\n", u, 0.35 * u
      printf "sway-c,%s,0,%g,0,0,13.02,0\n", u, 0.525 * u
      printf "yaw,%s,0,0,%g,0,5.61,8.6\n", u, 0.23 * u
      printf "yaw-b,%s,0,0,%g,0,5.61,8.6\n", u, 0.115 * u
      printf "sway-yaw-1,%s,0,%g,%g,0,14.22,8.6\n", u, -0.35 * u, 0.23 * u
      printf "sway-yaw-2,%s,0,%g,%g,0,9.34,8.6\n", u, -0.2 * u, 0.23 * u
    }' >>"$PLAN"
  done
  $PMM synth fixtures/osv-speeds/truth.coefficients.json --plan "$PLAN" --samples-per-period 20000 \
    --periods 4 --digits 9 --out "$CAMPAIGN" >/dev/null
fi
ROWS=$(cat "$CAMPAIGN"/*.csv | wc -l)
BYTES=$(du -cb "$CAMPAIGN"/*.csv | tail -1 | cut -f1)
echo
echo "## identify: $(ls "$CAMPAIGN"/*.csv | wc -l) runs, $ROWS rows, $((BYTES / 1000000)) MB of CSV"
# The two alternate, run by run, so that a change of the machine's load between them
# does not enter the ratio.
READ="import glob, polars as pl; [pl.read_csv(f) for f in sorted(glob.glob('$CAMPAIGN/*.csv'))]"
F_ID=$(mktemp)
F_PL=$(mktemp)
$PMM identify "$CAMPAIGN/campaign.json" --out "$WORK/identify-out" >/dev/null 2>&1
python3 -c "$READ"
for ((i = 0; i < 2 * RUNS; i++)); do
  /usr/bin/time -f "%e %M" -a -o "$F_ID" $PMM identify "$CAMPAIGN/campaign.json" --out "$WORK/identify-out" >/dev/null 2>&1
  /usr/bin/time -f "%e %M" -a -o "$F_PL" python3 -c "$READ"
done
med() { sort -n "$1" | awk '{t[NR]=$1; m[NR]=$2} END {k=int((NR+1)/2); printf "%.2f s (peak %d MB)", t[k], m[k]/1024}'; }
T_ID=$(med "$F_ID")
T_PL=$(med "$F_PL")
rm -f "$F_ID" "$F_PL"
echo "pmm identify (median of $((2 * RUNS)))                $T_ID"
echo "python3 -c polars read_csv, same files  $T_PL"
awk -v a="${T_ID%% *}" -v b="${T_PL%% *}" 'BEGIN {printf "ratio                                 %.2f x (target <= 1.1)\n", a / b}'

echo
echo "## uncertainty (whole process)"
echo "Mariner, 10,000 samples of a 600 s 35° turn:"
echo "  default integrator   $(median $PMM uncertainty fixtures/mariner/mariner.coefficients.json --assume-se 0.05 --rudder 35 --duration 600 --samples 10000 --no-ranking --out "$WORK/u-mariner")  (target <= 5 s)"
$PMM identify fixtures/osv-tunnel/realistic/campaign.json --out "$WORK/osv-tunnel" >/dev/null 2>&1
TUNNEL=$(ls "$WORK"/osv-tunnel/*.coefficients.json | head -1)
echo "OSV tunnel hull identified from fixtures/osv-tunnel/realistic + azimuth thrusters, 2,000 samples of a 600 s 20° turn:"
echo "  default integrator   $(median $PMM uncertainty "$TUNNEL" fixtures/osv-sim/azimuth.coefficients.json --rudder 20 --duration 600 --samples 2000 --no-ranking --out "$WORK/u-osv")  (target <= 3 s)"

if [ -z "${SKIP_CRITERION:-}" ]; then
  echo
  echo "## criterion"
  cargo bench --locked --bench simulate -- --noplot 2>/dev/null | grep -E "evaluations|time:|^[a-z].*/"
  cargo bench --locked --bench identify -- --noplot 2>/dev/null | grep -E "time:|^[a-z].*/"
fi
