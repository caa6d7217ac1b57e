#!/usr/bin/env python3
"""Writes fixtures/formats/: the bare-hull campaign of fixtures/osv-bare as a user's
folders would hold it from each CFD code and from a towing tank. Independent of pmm's
readers (Python's standard library only), so that the twins test them.

- openfoam-com/: postProcessing/forces/<run>/0/{force,moment}.dat and a restart
  folder <t>/ (the first part runs 10 s past the restart with wrong values, which the
  restart replaces), CofR (1.5, -0.25, 0) m off the origin; `file` names the folder.
- openfoam-org/: postProcessing/forces/<run>/0/forces.dat, ((pressure)(viscous)) groups,
  no CofR line but a moment_point in the manifest.
- starccm-xy/: an XY-plot export with a time column per series, forces in kN.
- cfx/: a cfx5mondata monitor export, forces in N.
- tank-totals/: the same hull at model scale 1:15 in fresh water, as a dynamometer
  reports it: the hydrodynamic force minus the model's rigid-body inertial force, in a
  z-up frame with y to port, the surge force on the balance (opposite sign).

Usage: python3 scripts/make-format-fixtures.py   (from the crate root)
"""
import json
import math
import os
import shutil

ROOT = os.path.join(os.path.dirname(__file__), "..")
SRC = os.path.join(ROOT, "fixtures", "osv-bare")
OUT = os.path.join(ROOT, "fixtures", "formats")

COFR = (1.5, -0.25, 0.0)
LAMBDA = 15.0
RHO_TANK = 1000.0
MODEL = {"lpp": 74.4 / LAMBDA, "mass": 1358.0, "izz": 2089.0, "xg": -0.05, "rho": RHO_TANK}


def rows_of(name):
    with open(os.path.join(SRC, name)) as f:
        lines = f.read().splitlines()[1:]
    return [[float(x) for x in l.split(",")] for l in lines]


def manifest():
    with open(os.path.join(SRC, "campaign.json")) as f:
        return json.load(f)


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def save(name, m):
    write(os.path.join(OUT, name, "campaign.json"), json.dumps(m, indent=2) + "\n")


def openfoam_com():
    m = manifest()
    for run in m["runs"]:
        rows = rows_of(run["file"])
        cut = len(rows) * 2 // 3
        restart_t = rows[cut][0]
        base = f"postProcessing/forces/{run['id']}"
        # Part 0 runs 10 samples past the restart, with values the restart corrects.
        parts = [("0", rows[: cut + 10], True), (f"{restart_t:.6g}", rows[cut:], False)]
        for folder, part, spoiled in parts:
            f_lines = [f"# Force\n# CofR                : ({COFR[0]} {COFR[1]} {COFR[2]})\n#\n"
                       "# Time          \ttotal_x\ttotal_y\ttotal_z\tpressure_x\tpressure_y\tpressure_z\tviscous_x\tviscous_y\tviscous_z\n"]
            m_lines = [f_lines[0].replace("# Force", "# Moment")]
            for i, (t, x, y, n) in enumerate(part):
                if spoiled and i >= cut:
                    x, y, n = x + 1e6, y - 1e6, n * 7.0
                nc = n - (COFR[0] * y - COFR[1] * x)
                px, py = 0.8 * x, 0.7 * y
                f_lines.append(f"{t!r}\t{x!r}\t{y!r}\t0\t{px!r}\t{py!r}\t0\t{x - px!r}\t{y - py!r}\t0\n")
                pn = 0.6 * nc
                m_lines.append(f"{t!r}\t0\t0\t{nc!r}\t0\t0\t{pn!r}\t0\t0\t{nc - pn!r}\n")
            write(os.path.join(OUT, "openfoam-com", base, folder, "force.dat"), "".join(f_lines))
            write(os.path.join(OUT, "openfoam-com", base, folder, "moment.dat"), "".join(m_lines))
        run["file"] = base + "/"
        for k in ("format", "columns"):
            run.pop(k, None)
    save("openfoam-com", m)


def openfoam_org():
    m = manifest()
    point = [2.0, 0.5, -1.0]
    for run in m["runs"]:
        rows = rows_of(run["file"])
        lines = ["# Forces\n# Time                forces(pressure viscous porous) moment(pressure viscous porous)\n"]
        for t, x, y, n in rows:
            n_p = n - (point[0] * y - point[1] * x)
            lines.append(f"{t!r}\t(({0.5 * x!r} {0.5 * y!r} 0) ({x - 0.5 * x!r} {y - 0.5 * y!r} 0) (0 0 0))"
                         f" ((0 0 {0.25 * n_p!r}) (0 0 {n_p - 0.25 * n_p!r}) (0 0 0))\n")
        rel = f"postProcessing/forces/{run['id']}/0/forces.dat"
        write(os.path.join(OUT, "openfoam-org", rel), "".join(lines))
        run["file"] = rel
        run["moment_point"] = point
        for k in ("format", "columns"):
            run.pop(k, None)
    save("openfoam-org", m)


def starccm_xy():
    m = manifest()
    for run in m["runs"]:
        rows = rows_of(run["file"])
        names = ["Fx Monitor", "Fy Monitor", "Mz Monitor"]
        units = ["kN", "kN", "kN-m"]
        head = []
        for nm, u in zip(names, units):
            head += [f'"{nm}: Physical Time (s)"', f'"{nm}: {nm} ({u})"']
        lines = [",".join(head) + "\n"]
        for t, x, y, n in rows:
            lines.append(",".join(f"{v!r}" for v in (t, x / 1e3, t, y / 1e3, t, n / 1e3)) + "\n")
        name = f"{run['id']}-xy.csv"
        write(os.path.join(OUT, "starccm-xy", name), "".join(lines))
        run["file"] = name
        run["columns"] = {"X": "Fx Monitor", "Y": "Fy Monitor", "N": "Mz Monitor"}
        for k in ("format", "units"):
            run.pop(k, None)
    save("starccm-xy", m)


def cfx():
    m = manifest()
    for run in m["runs"]:
        rows = rows_of(run["file"])
        lines = ['"Accumulated Time Step","Time [ s ]","USER POINT,Force X [ N ]",'
                 '"USER POINT,Force Y [ N ]","USER POINT,Torque Z [ N m ]"\n']
        for i, (t, x, y, n) in enumerate(rows):
            lines.append(f"{i + 1},{t!r},{x!r},{y!r},{n!r}\n")
        name = f"{run['id']}-mon.csv"
        write(os.path.join(OUT, "cfx", name), "".join(lines))
        run["file"] = name
        run["columns"] = {"time": "Time", "X": "Force X", "Y": "Force Y", "N": "Torque Z"}
        for k in ("format", "units"):
            run.pop(k, None)
    save("cfx", m)


def rigid_body(t, speed, omega, amp):
    """m(u' - v r - xg r^2), m(v' + u r + xg r'), Izz r' + m xg (v' + u r) of the
    prescribed motion u = U + u^ cos wt, v = v^ cos wt, r = r^ cos wt."""
    c, s = math.cos(omega * t), math.sin(omega * t)
    du, v, r = amp["u"] * c, amp["v"] * c, amp["r"] * c
    udot, vdot, rdot = -amp["u"] * omega * s, -amp["v"] * omega * s, -amp["r"] * omega * s
    u = speed + du
    mm, iz, xg = MODEL["mass"], MODEL["izz"], MODEL["xg"]
    return (mm * (udot - v * r - xg * r * r),
            mm * (vdot + u * r + xg * rdot),
            iz * rdot + mm * xg * (vdot + u * r))


def tank_totals():
    m = manifest()
    k = math.sqrt(LAMBDA)
    force = (RHO_TANK / m["ship"]["rho"]) / LAMBDA ** 3
    m["name"] = "OSV bare hull, model 1:15 in the towing tank (dynamometer totals)"
    m["model"] = {k2: v for k2, v in MODEL.items() if k2 != "lpp"} | {"scale": LAMBDA}
    m["reference_speed"] = m["reference_speed"] / k
    for run in m["runs"]:
        rows = rows_of(run["file"])
        speed, omega = run["speed"] / k, run["omega"] * k
        a = run["amplitude"]
        amp = {"u": a.get("u", 0.0) / k, "v": a.get("v", 0.0) / k, "r": a.get("r", 0.0) * k}
        lines = ["t_s,Fx_balance_N,Fy_N,Mz_Nm\n"]
        for t, x, y, n in rows:
            tm = t / k
            hx, hy, hn = x * force, y * force, n * force / LAMBDA
            rx, ry, rn = rigid_body(tm, speed, omega, amp)
            tx, ty, tn = hx - rx, hy - ry, hn - rn
            # z-up, y to port; the balance reports the surge force on itself.
            lines.append(f"{tm!r},{-tx!r},{-ty!r},{-tn!r}\n")
        name = f"{run['id']}-tank.csv"
        write(os.path.join(OUT, "tank-totals", name), "".join(lines))
        run["file"] = name
        run["speed"] = speed
        run["omega"] = omega
        run["amplitude"] = {key: amp[key] for key in a}
        run["columns"] = {"time": "t_s", "X": "-Fx_balance_N", "Y": "Fy_N", "N": "Mz_Nm"}
        run["axes"] = {"x": "x", "y": "-y", "z": "-z"}
        run["forces"] = "total"
        run.pop("units", None)
    save("tank-totals", m)


if __name__ == "__main__":
    shutil.rmtree(OUT, ignore_errors=True)
    openfoam_com()
    openfoam_org()
    starccm_xy()
    cfx()
    tank_totals()
    print("wrote", os.path.relpath(OUT, ROOT))
