#!/usr/bin/env python3
"""Builds fixtures/kvlcc2/mmg.coefficients.json: the KVLCC2's MMG model identified by
`pmm identify` from the HMRI component captive tests (fixtures/kvlcc2/campaign.json,
its `static_table.mmg`), carried to full scale.

(a) `pmm identify` writes appended.mmg.coefficients.json: the wake (w_P0, C1, C2±),
    t_P, the rudder's ε, κ, neutral angle, γ_R±, t_R, a_H, x′_H and the hull's v terms
    from the tests; the r terms, added masses, x′_P, x′_R, l′_R and f_α borrowed from
    fixtures/kvlcc2/mmg-published.coefficients.json (each says so in `from`); the
    propeller rate, the identified model's self-propulsion point at U0.
(b) The HMRI model's mass 3123 kg, k_zz = 0.253 Lpp (about G, carried to midship),
    x_G = +3.5 % Lpp (hmri-model.json).
(c) The static tests held r at 0 and the r terms are published: the envelope says
    nothing about r (as for the Abkowitz file).
(d) `pmm scale` to the ship (Lpp 320 m, ρ 1025 kg/m³, Froude-similar 15.5 kn), and
    SIMMAN's steering gear (35°, 2.34 °/s).

Usage: python3 scripts/make-kvlcc2-mmg.py [PMM [OUT]]
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REF = os.path.join(ROOT, "..", "shared", "reference", "kvlcc2")
PMM = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "pmm")
OUT = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "fixtures", "kvlcc2",
                                                         "mmg.coefficients.json")


def main():
    with open(os.path.join(REF, "hmri-model.json")) as f:
        hmri = json.load(f)
    with tempfile.TemporaryDirectory() as tmp:
        # From the checkout's root, with the manifest's path relative to it: the file's
        # `source` then names the open-water table as the manifest does, on any machine.
        subprocess.run([PMM, "identify", "fixtures/kvlcc2/campaign.json", "--out", tmp],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       cwd=ROOT)
        with open(os.path.join(tmp, "appended.mmg.coefficients.json")) as f:
            model = json.load(f)
        lpp = model["ship"]["lpp"]
        mass = hmri["mass_kg"]
        xg = hmri["lcg_percent_lpp_forward_of_midships"] / 100 * lpp
        model["ship"]["mass"] = mass
        model["ship"]["izz"] = mass * (hmri["izz_radius_of_gyration_over_lpp"] * lpp) ** 2 \
            + mass * xg ** 2
        model["ship"]["xg"] = xg
        model["validity"].pop("r", None)
        model["name"] = "KVLCC2, MMG model identified from the HMRI component captive tests"
        model["notes"] = model.get("notes", []) + [
            "mass 3123 kg, k_zz = 0.253 Lpp about G (carried to midship), x_G = +3.5 % Lpp: "
            "hmri-model.json",
            "built by scripts/make-kvlcc2-mmg.py",
        ]
        ms = os.path.join(tmp, "model-scale.json")
        with open(ms, "w") as f:
            json.dump(model, f, indent=1)
        subprocess.run([PMM, "scale", ms, "--lpp", "320", "--rho", "1025", "--out", OUT],
                       check=True, stdout=subprocess.DEVNULL)
    with open(OUT) as f:
        ship = json.load(f)
    ship["rudder"] = {"max_deg": 35.0, "rate_max_degps": 2.34, "time_constant_s": 0.0}
    with open(OUT, "w") as f:
        json.dump(ship, f, indent=1, ensure_ascii=False)
        f.write("\n")
    print(f"wrote {os.path.relpath(OUT, ROOT)}")


if __name__ == "__main__":
    main()
