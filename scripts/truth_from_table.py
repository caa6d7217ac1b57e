#!/usr/bin/env python3
"""Writes a pmm coefficient file from the thesis's derivative table.

usage: truth_from_table.py TABLE.csv COLUMN NAME OUT.json [--coupling]

TABLE.csv is shared/reference/osv-derivatives.csv (nondimensional x 1e5, Tab. 6.2/6.3);
COLUMN is bare_hull or tunnel_propeller. The ship is the thesis's OSV at Fn 0.074:
L = 74.4 m, rho = 1025 kg/m3, U0 = 2.0 m/s (shared/reference/osv-ship.json).
With --coupling, every sway, yaw and sway-yaw term T_m gets the surge couplings
T'_mu = (p + 0.1) T'_m and T'_muu = (p (p - 1) / 2 - 0.05) T'_m, p being the power of U in
the term's prime divisor (App. E): p T'_m and p(p-1)/2 T'_m alone would keep the
per-speed nondimensional value T'_m(U) the same at every speed (to second order), so the
0.1 and -0.05 are the known amounts by which it changes with speed.
Only the standard library is used.
"""
import csv
import json
import sys


TOKENS = ["udot", "vdot", "rdot", "u", "v", "r", "d"]


def u_power(name):
    """Power of U in the prime divisor of a term name (App. E rule)."""
    body, p = name[1:], 2
    if body == "0":
        return 2
    while body:
        tok = next(t for t in TOKENS if body.startswith(t))
        body = body[len(tok):]
        p -= {"u": 1, "v": 1, "r": 1, "udot": 2, "vdot": 2, "rdot": 2, "d": 0}[tok]
    return p


def main():
    table, column, name, out = sys.argv[1:5]
    coupling = "--coupling" in sys.argv[5:]
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    derivatives = {r["name"]: {"nd": float(r[column]) * 1e-5} for r in rows}
    if coupling:
        for r in rows:
            n = r["name"]
            if n[1:] == "0" or "u" in n[1:]:  # constants and surge terms have no coupling
                continue
            t, p = float(r[column]) * 1e-5, u_power(n)
            derivatives[n + "u"] = {"nd": (p + 0.1) * t}
            derivatives[n + "uu"] = {"nd": (p * (p - 1) / 2 - 0.05) * t}
    doc = {
        "format": "pmm-coefficients/1",
        "name": name,
        "ship": {"lpp": 74.4, "rho": 1025.0},
        "reference_speed": 2.0,
        "speed_scaling": "fixed",
        "rigid_body": "separate",
        "derivatives": derivatives,
    }
    with open(out, "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
