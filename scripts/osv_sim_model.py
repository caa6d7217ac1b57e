#!/usr/bin/env python3
"""Writes the OSV simulation model: fixtures/osv-sim/{hull,hull-bare,azimuth,thrusters,
low-speed}.coefficients.json.

hull:    Tab. 6.3 (working tunnel propeller, x 1e-5) with a documented mass: the thesis
         gives Izz = 1.66e9 kg m2 but no mass; m = Izz / (0.25 L)^2 = 4.80e6 kg, xG = 0
         (radius of gyration 0.25 L).
hull-bare: the same from the bare-hull column of Tab. 6.3 (the hull a bow thruster
         device is added to).
azimuth: two stern azimuth thrusters steered together, each with the Tab. 6.12 terms of
         the port thruster with the tunnel propeller working (Y_d, Y_ddd, N_d, N_ddd), so
         twice those values; X0 set so that X = 0 at U0 (the longitudinal balance of
         Eq. 6.22: the thesis's X0P = 2 x 125.57e-5 would leave 26.7e-5 of surplus).
         The steering gear: 35 deg, 18 deg/s (an azimuth speed of 3 rpm), no lag.
thrusters: the same two thrusters as devices (`azimuth_thrusters`, simulated with the
         corrector of Eq. 6.25-6.26 and, when asked, the cross-flow of Eq. 6.27-6.28):
         each with the Tab. 6.12 terms, X0 half the balance, 34.4 m aft of G
         (k_n = -14.34 k_y with D = 2.4 m), 5.0 m to port/starboard (not published;
         assumed), n = 1.140 Hz and w = 0.1155 (the delta = 0 propulsion point with the
         tunnel propeller: `pmm thruster points --resistance 25448 --thrust-deduction
         0.1101 --wake 0.1155`, t and w calibrated on Tab. 6.10). Each carries its
         open-water thrust K_T(J) (kFx at 0 deg of OPEN_WATER.csv, the thesis's Ka 4-70
         unit), which the low-speed hull hands over to.
low-speed: the low-speed hull (`low_speed`) for maneuvers at rest: cross-flow drag with
         C_D = 0.67, Hoerner's 2D curve at B/2T = 17.6/10 = 1.76 (Fossen 2021, Sec. 6.7;
         digitized by Leite et al. 1998), over the length from -L/2 to L/2 about G (xG = 0
         amidships, assumed) at the draft 5.0 m; the resistance at U0 from the bare hull's
         X0 (15.56 kN, Tab. 6.11; a tunnel thruster is a device beside it);
         handover between u = 0.9 and 1.8 m/s (1.8 m/s = U0 (1 + min du'), the slowest
         forward speed the surge runs tested; 0.9 m/s half of it, assumed).
usage: scripts/osv_sim_model.py TABLE.csv THRUSTER.csv OPEN_WATER.csv OUTDIR
e.g.   scripts/osv_sim_model.py ../shared/reference/osv-derivatives.csv \
         ../shared/reference/osv-port-thruster-derivatives.csv \
         ../shared/reference/osv-azimuth-thruster.csv fixtures/osv-sim
"""
import csv
import json
import os
import sys


def main():
    table, thruster, open_water, out = sys.argv[1:5]
    kt = [
        [float(r["J"]), float(r["kFx"])]
        for r in csv.DictReader(open(open_water, newline=""))
        if r["turn"] == "port" and float(r["delta_deg"]) == 0.0
    ]
    rows = list(csv.DictReader(open(table, newline="")))
    lpp, izz = 74.4, 1.66e9
    mass = izz / (0.25 * lpp) ** 2
    ship = {"lpp": lpp, "rho": 1025.0, "mass": mass, "izz": izz, "xg": 0.0, "beam": 17.6, "draft": 5.0}
    hull = {
        "format": "pmm-coefficients/1",
        "name": "OSV hull with working tunnel propeller (Tab. 6.3), Fn 0.074",
        "ship": ship,
        "reference_speed": 2.0,
        "speed_scaling": "fixed",
        "rigid_body": "separate",
        "derivatives": {r["name"]: {"nd": float(r["tunnel_propeller"]) * 1e-5} for r in rows},
    }
    bare = dict(hull, name="OSV bare hull (Tab. 6.3), Fn 0.074")
    bare["derivatives"] = {r["name"]: {"nd": float(r["bare_hull"]) * 1e-5} for r in rows}
    th = {r["name"]: float(r["with_tunnel_propeller"]) * 1e-5 for r in csv.DictReader(open(thruster, newline=""))}
    x0 = -hull["derivatives"]["X0"]["nd"]
    azimuth = {
        "format": "pmm-coefficients/1",
        "name": "two azimuth thrusters (Tab. 6.12, tunnel propeller working), balanced at U0",
        "ship": ship,
        "reference_speed": 2.0,
        "speed_scaling": "fixed",
        "rigid_body": "separate",
        "rudder": {"max_deg": 35.0, "rate_max_degps": 18.0, "time_constant_s": 0.0},
        "derivatives": {
            "X0": {"nd": x0},
            "Yd": {"nd": 2 * th["Ydelta"]},
            "Yddd": {"nd": 2 * th["Ydeltadeltadelta"]},
            "Nd": {"nd": 2 * th["Ndelta"]},
            "Nddd": {"nd": 2 * th["Ndeltadeltadelta"]},
        },
    }
    device = lambda name, y: {
        "name": name,
        "x_m": -34.4,
        "y_m": y,
        "diameter_m": 2.4,
        "rate_hz": 1.140,
        "wake": 0.1155,
        "x0": x0 / 2,
        "yd": th["Ydelta"],
        "yddd": th["Ydeltadeltadelta"],
        "nd": th["Ndelta"],
        "nddd": th["Ndeltadeltadelta"],
        "open_water": kt,
    }
    thrusters = {
        "format": "pmm-coefficients/1",
        "name": "two azimuth thrusters as devices (Tab. 6.12, tunnel propeller working), balanced at U0",
        "ship": ship,
        "reference_speed": 2.0,
        "speed_scaling": "fixed",
        "rigid_body": "separate",
        "rudder": {"max_deg": 35.0, "rate_max_degps": 18.0, "time_constant_s": 0.0},
        "derivatives": {},
        "azimuth_thrusters": [device("port", -5.0), device("starboard", 5.0)],
        "azimuth_options": {"corrector": True},
    }
    u0 = 2.0
    low = {
        "format": "pmm-coefficients/1",
        "name": "OSV low-speed hull: cross-flow drag (Hoerner C_D), resistance from the bare hull's X0",
        "ship": ship,
        "reference_speed": u0,
        "speed_scaling": "fixed",
        "rigid_body": "separate",
        "derivatives": {},
        "low_speed": {
            "handover_u_m_s": [0.9, 1.8],
            "draft_m": 5.0,
            "x_aft_m": -lpp / 2,
            "x_fore_m": lpp / 2,
            "drag_coefficient": 0.67,
            "resistance_at_u0_n": round(-bare["derivatives"]["X0"]["nd"] * 0.5 * 1025.0 * u0**2 * lpp**2, 1),
            "source": "C_D: Hoerner's 2D cross-flow curve at B/2T = 1.76 (Fossen 2021, Sec. 6.7), an assumption, not a test; resistance: the bare hull's X0 of Tab. 6.3 at U0 (Tab. 6.11); handover: from the slowest tested forward speed (1.8 m/s) down to half of it",
        },
    }
    os.makedirs(out, exist_ok=True)
    for name, doc in [("hull", hull), ("hull-bare", bare), ("azimuth", azimuth), ("thrusters", thrusters), ("low-speed", low)]:
        with open(os.path.join(out, f"{name}.coefficients.json"), "w") as f:
            json.dump(doc, f, indent=2)
            f.write("\n")


if __name__ == "__main__":
    main()
