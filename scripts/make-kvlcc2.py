#!/usr/bin/env python3
"""Builds the KVLCC2 simulation model, fixtures/kvlcc2/full-scale.coefficients.json.

(a) The static derivatives pmm identifies from the HMRI captive tests
    (fixtures/kvlcc2/campaign.json: v, δ and u terms, totals with rudder and propeller).
(b) The r-dependent hull terms and the added masses of Yasukawa & Yoshimura (2015),
    converted from the MMG prime system (forces / ½ρU²Ld, moment / ½ρU²L²d, masses /
    ½ρL²d, inertia / ½ρL⁴d) to pmm's (L², L³, L³, L⁵): every value × d/L, with the
    7 m model's d/L = 0.46/7. v′ = v/U and r′ = rL/U are the same in both, so
    Y′_r(pmm) = Y′_r(MMG)·d/L; the added masses become Xudot = −m′x·d/L,
    Yvdot = −m′y·d/L, Nrdot = −J′z·d/L.
(c) The HMRI model's mass 3123 kg, k_zz = 0.253 Lpp, x_G = +3.5 % Lpp (forward of
    midships, the origin).
The surge balance: the static X′ are totals at the model self-propulsion rate 9.9 rps,
X0 = X′(U0) is the model-scale imbalance at that rate; the ship approaches at its own
self-propulsion point (SIMMAN: 15.5 kn), so X0 is set to 0 and the u terms keep the
fixed-rps dependence of X on speed. The rudder terms are those of the totals (the
rudder in the propeller slipstream at 9.9 rps).
Then `pmm scale` carries the set to the ship (Lpp 320 m, ρ 1025, Froude-similar speed
7.973 m/s = 15.5 kn) and the SIMMAN steering gear (35°, 2.34 °/s) is set.

Usage: python3 scripts/make-kvlcc2.py [PMM [OUT]]   (PMM: the pmm binary, default
target/release/pmm; OUT: default fixtures/kvlcc2/full-scale.coefficients.json)
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REF = os.path.join(ROOT, "..", "shared", "reference", "kvlcc2")
PMM = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "pmm")

# MMG names → pmm names (canonical spelling of spec §1).
R_TERMS = {
    "Xvr": "Xrv", "Xrr": "Xrr",
    "Yr": "Yr", "Yvvr": "Yvvr", "Yvrr": "Yrrv", "Yrrr": "Yrrr",
    "Nr": "Nr", "Nvvr": "Nvvr", "Nvrr": "Nrrv", "Nrrr": "Nrrr",
}


def main():
    with open(os.path.join(REF, "yasukawa2015-mmg-kvlcc2.json")) as f:
        mmg = json.load(f)
    with open(os.path.join(REF, "hmri-model.json")) as f:
        hmri = json.load(f)
    d_over_l = mmg["model"]["draft_m"] / mmg["model"]["lpp_m"]
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([PMM, "identify", os.path.join(ROOT, "fixtures/kvlcc2/campaign.json"),
                        "--out", tmp], check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(tmp, "appended.coefficients.json")) as f:
            model = json.load(f)
    lpp = model["ship"]["lpp"]
    notes = []
    x0 = model["derivatives"]["X0"]
    notes.append(f"X0 set to 0 (the ship's self-propulsion point at U0); the model-scale "
                 f"imbalance at 9.9 rps was {x0['nd']:.4e}")
    x0.update({"nd": 0.0, "si": 0.0, "se": 0.0, "method": "balance", "from": "balance at U0"})
    # The balance is set, not estimated: it leaves the covariance.
    cov = model.get("covariance")
    if cov and "X0" in cov["names"]:
        k = cov["names"].index("X0")
        cov["names"].pop(k)
        cov["matrix"].pop(k)
        for row in cov["matrix"]:
            row.pop(k)
    del model["derivatives"]["X0"]["se"]
    src = "Yasukawa & Yoshimura (2015), MMG, × d/L = %.6f" % d_over_l
    for mmg_name, name in R_TERMS.items():
        model["derivatives"][name] = {"nd": mmg["hull"][mmg_name] * d_over_l,
                                      "from": src, "method": "published"}
    am = mmg["added_mass"]
    for name, value in (("Xudot", -am["mx"]), ("Yvdot", -am["my"]), ("Nrdot", -am["Jz"])):
        model["derivatives"][name] = {"nd": value * d_over_l, "from": src, "method": "published"}
    rho = model["ship"]["rho"]
    mass = hmri["mass_kg"]
    model["ship"]["mass"] = mass
    model["ship"]["izz"] = mass * (hmri["izz_radius_of_gyration_over_lpp"] * lpp) ** 2
    model["ship"]["xg"] = hmri["lcg_percent_lpp_forward_of_midships"] / 100 * lpp
    # The static tests held r at 0; the r-terms are published: their range is not known
    # to this set, so the envelope says nothing about r.
    model["validity"].pop("r", None)
    model["name"] = "KVLCC2 (HMRI static tests + Yasukawa & Yoshimura r-terms and added masses)"
    model["source"] = ("HMRI static captive tests (SIMMAN 2014) identified by pmm; "
                       "r-terms and added masses from Yasukawa & Yoshimura (2015); "
                       "built by scripts/make-kvlcc2.py")
    model["notes"] = notes + [
        "the r-terms are the MMG hull's alone: the rudder's contribution to them (its "
        "flow angle l_R r') is not in this set",
        f"m' = {mass / (0.5 * rho * lpp ** 3):.5f} at model scale",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        ms = os.path.join(tmp, "model-scale.json")
        with open(ms, "w") as f:
            json.dump(model, f, indent=1)
        out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(
            ROOT, "fixtures/kvlcc2/full-scale.coefficients.json")
        subprocess.run([PMM, "scale", ms, "--lpp", "320", "--rho", "1025", "--out", out],
                       check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        ship = json.load(f)
    ship["rudder"] = {"max_deg": 35.0, "rate_max_degps": 2.34, "time_constant_s": 0.0}
    with open(out, "w") as f:
        json.dump(ship, f, indent=1)
        f.write("\n")
    print(f"wrote {os.path.relpath(out, ROOT)}")


if __name__ == "__main__":
    main()
