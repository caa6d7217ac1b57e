#!/usr/bin/env python3
"""Writes a pmm coefficient file from the thesis's derivative table.

usage: truth_from_table.py TABLE.csv COLUMN NAME OUT.json

TABLE.csv is shared/reference/osv-derivatives.csv (nondimensional x 1e5, Tab. 6.2/6.3);
COLUMN is bare_hull or tunnel_propeller. The ship is the thesis's OSV at Fn 0.074:
L = 74.4 m, rho = 1025 kg/m3, U0 = 2.0 m/s (shared/reference/osv-ship.json).
Only the standard library is used.
"""
import csv
import json
import sys


def main():
    table, column, name, out = sys.argv[1:5]
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    derivatives = {r["name"]: {"nd": float(r[column]) * 1e-5} for r in rows}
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
