#!/usr/bin/env python3
"""The KVLCC2 blind prediction: the SIMMAN maneuvers (35° turns both ways, 10°/10° and
20°/20° zig-zags both ways; Lpp 320 m, 15.5 kn, steering gear 35° and 2.34 °/s) of three
models, printed as one Markdown table:

- MMG, identified: fixtures/kvlcc2/mmg.coefficients.json (`pmm identify` on the HMRI
  component tests, scripts/make-kvlcc2-mmg.py), with the 95 % band (2.5 and 97.5
  percentiles) of `pmm uncertainty` drawing every identified parameter from its se
  (the borrowed ones held);
- MMG, published: fixtures/kvlcc2/mmg-published.coefficients.json (Yasukawa & Yoshimura
  2015), no se: nominal only;
- MMG, free-running: fixtures/kvlcc2/mmg-free.coefficients.json (the identified model
  updated from the nine HSVA zig-zags, scripts/make-kvlcc2-free.sh), with the band of
  its posterior covariance;
- Abkowitz: fixtures/kvlcc2/full-scale.coefficients.json (the static totals and the
  published r terms), with the band of its static derivatives' covariance.

No free-running record of these maneuvers is in the repository (the HSVA records are
other zig-zags, all to starboard first).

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
MODELS = [
    ("MMG, identified", "fixtures/kvlcc2/mmg.coefficients.json", True),
    ("MMG, published", "fixtures/kvlcc2/mmg-published.coefficients.json", False),
    ("MMG, free-running", "fixtures/kvlcc2/mmg-free.coefficients.json", True),
    ("Abkowitz", "fixtures/kvlcc2/full-scale.coefficients.json", True),
]
MANEUVERS = [
    ("35° turn to starboard", ["--rudder", "35", "--side", "starboard", "--duration", "2400"]),
    ("35° turn to port", ["--rudder", "35", "--side", "port", "--duration", "2400"]),
    ("10°/10° zig-zag, starboard first", ["--maneuver", "zigzag", "--rudder", "10", "--heading", "10", "--side", "starboard", "--duration", "1500"]),
    ("10°/10° zig-zag, port first", ["--maneuver", "zigzag", "--rudder", "10", "--heading", "10", "--side", "port", "--duration", "1500"]),
    ("20°/20° zig-zag, starboard first", ["--maneuver", "zigzag", "--rudder", "20", "--heading", "20", "--side", "starboard", "--duration", "1500"]),
    ("20°/20° zig-zag, port first", ["--maneuver", "zigzag", "--rudder", "20", "--heading", "20", "--side", "port", "--duration", "1500"]),
]
TURN = [("advance_m", "AD", " m"), ("tactical_diameter_m", "TD", " m")]
ZIGZAG = [("overshoot1_deg", "OS1", "°"), ("overshoot2_deg", "OS2", "°")]


def cell(m, unit, band):
    if m is None:
        return "–"
    text = f"{m['nominal']:.0f}{unit}" if unit == " m" else f"{m['nominal']:.1f}{unit}"
    if band and m.get("p2.5") is not None:
        fmt = "{:.0f}" if unit == " m" else "{:.1f}"
        text += f" ({fmt.format(m['p2.5'])}–{fmt.format(m['p97.5'])})"
    return text


def run(tmp, path, flags, sampled):
    out = os.path.join(tmp, str(abs(hash((path, tuple(flags))))))
    if sampled:
        subprocess.run([PMM, "uncertainty", os.path.join(ROOT, path), *flags, "--step", "0.5",
                        "--samples", SAMPLES, "--seed", "1", "--no-ranking", "--out", out],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(os.path.join(out, "uncertainty.json")) as f:
            return json.load(f)["measures"]
    subprocess.run([PMM, "simulate", os.path.join(ROOT, path), *flags, "--step", "0.5",
                    "--out", out], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    return {k: {"nominal": v} for k, v in m.items() if isinstance(v, (int, float))}


def main():
    print("| maneuver | " + " | ".join(name for name, _, _ in MODELS) + " |")
    print("|---|" + "---|" * len(MODELS))
    with tempfile.TemporaryDirectory() as tmp:
        for what, flags in MANEUVERS:
            keys = TURN if "turn" in what else ZIGZAG
            cells = []
            for _, path, sampled in MODELS:
                m = run(tmp, path, flags, sampled)
                cells.append("; ".join(f"{label} {cell(m.get(k), unit, sampled)}"
                                       for k, label, unit in keys))
            print(f"| {what} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
