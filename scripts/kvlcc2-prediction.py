#!/usr/bin/env python3
"""The KVLCC2 blind prediction: the SIMMAN maneuvers of fixtures/kvlcc2/full-scale.
coefficients.json (Lpp 320 m, 15.5 kn, steering gear 35° and 2.34 °/s), each with the
uncertainty of the static derivatives (`pmm uncertainty`, their covariance; the
published r-terms and added masses are held at their values), printed as a Markdown
table. No free-running record of these maneuvers is in the repository: the team
compares them with the model tests.

Usage: python3 scripts/kvlcc2-prediction.py [PMM] [SAMPLES]
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PMM = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "pmm")
SAMPLES = sys.argv[2] if len(sys.argv) > 2 else "500"
MODEL = os.path.join(ROOT, "fixtures/kvlcc2/full-scale.coefficients.json")

MANEUVERS = [
    ("35° turning circle to starboard", ["--rudder", "35", "--side", "starboard", "--duration", "1800"]),
    ("35° turning circle to port", ["--rudder", "35", "--side", "port", "--duration", "1800"]),
    ("10°/10° zig-zag, first to starboard", ["--maneuver", "zigzag", "--rudder", "10", "--heading", "10", "--side", "starboard", "--duration", "1500"]),
    ("10°/10° zig-zag, first to port", ["--maneuver", "zigzag", "--rudder", "10", "--heading", "10", "--side", "port", "--duration", "1500"]),
    ("20°/20° zig-zag, first to starboard", ["--maneuver", "zigzag", "--rudder", "20", "--heading", "20", "--side", "starboard", "--duration", "1500"]),
    ("20°/20° zig-zag, first to port", ["--maneuver", "zigzag", "--rudder", "20", "--heading", "20", "--side", "port", "--duration", "1500"]),
]
TURN = [("advance_m", "advance", " m"), ("transfer_m", "transfer", " m"),
        ("tactical_diameter_m", "tactical diameter", " m"),
        ("turning_diameter_m", "steady turning diameter", " m")]
ZIGZAG = [("overshoot1_deg", "first overshoot", "°"), ("overshoot2_deg", "second overshoot", "°")]


def cell(m, unit):
    if m is None:
        return "–"
    return f"{m['nominal']:.1f} ± {m['std']:.1f}{unit}"


def main():
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, (what, flags) in enumerate(MANEUVERS):
            out = os.path.join(tmp, str(i))
            subprocess.run([PMM, "uncertainty", MODEL, *flags, "--step", "0.5", "--samples", SAMPLES,
                            "--seed", "1", "--no-ranking", "--out", out],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            with open(os.path.join(out, "uncertainty.json")) as f:
                u = json.load(f)
            keys = TURN if "turning" in what else ZIGZAG
            rows.append((what, [(label, unit, u["measures"].get(k)) for k, label, unit in keys],
                         u["counts"]))
    print(f"| maneuver | measures (nominal ± std over {SAMPLES} draws of the static derivatives) |")
    print("|---|---|")
    for what, cells, counts in rows:
        text = "; ".join(f"{label} {cell(m, unit)}" for label, unit, m in cells)
        extra = "" if counts["diverged"] == 0 else f" ({counts['diverged']} draws diverged)"
        print(f"| {what} | {text}{extra} |")


if __name__ == "__main__":
    main()
