#!/usr/bin/env bash
# The KVLCC2 from captive to free-running: the captive MMG model
# (fixtures/kvlcc2/mmg.coefficients.json, the HMRI component tests) carried to the HSVA
# model's scale as the prior (fixtures/kvlcc2/mmg-hsva.coefficients.json: 7 m, fresh
# water, 3272 kg, k_zz 0.2486 L), updated from the nine HSVA zig-zags of
# fixtures/kvlcc2/free-running.json, and the update carried back to the ship
# (fixtures/kvlcc2/mmg-free.coefficients.json: 320 m, the mass, inertia and steering
# gear of mmg.coefficients.json). Then pmm validate scores the three models on the
# nine records into target/kvlcc2-validate/.
#
# Usage: scripts/make-kvlcc2-free.sh [PMM]   (default target/release/pmm)
set -euo pipefail
cd "$(dirname "$0")/.."
PMM=${1:-target/release/pmm}
work=target/kvlcc2-free
rm -rf "$work"
"$PMM" scale fixtures/kvlcc2/mmg.coefficients.json --lpp 7.0 --rho 1000 --mass 3272 \
  --izz 9908.6 --out fixtures/kvlcc2/mmg-hsva.coefficients.json
"$PMM" identify fixtures/kvlcc2/free-running.json --out "$work"
read -r mass izz xg < <(python3 -c "
import json
s = json.load(open('fixtures/kvlcc2/mmg.coefficients.json'))['ship']
print(s['mass'], s['izz'], s['xg'])")
"$PMM" scale "$work/free-running.coefficients.json" --lpp 320 --rho 1025 --mass "$mass" \
  --izz "$izz" --xg "$xg" --out fixtures/kvlcc2/mmg-free.coefficients.json
"$PMM" validate fixtures/kvlcc2/mmg.coefficients.json \
  fixtures/kvlcc2/mmg-published.coefficients.json fixtures/kvlcc2/mmg-free.coefficients.json \
  --free fixtures/kvlcc2/free-running.json --out target/kvlcc2-validate
