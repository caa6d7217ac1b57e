#!/usr/bin/env python3
"""Builds fixtures/kvlcc2/mmg-published.coefficients.json: the MMG model of the KVLCC2
as Yasukawa & Yoshimura (2015) publish it (../shared/reference/kvlcc2/
yasukawa2015-mmg-kvlcc2.json), at full scale.

- Hull, added masses, propeller and rudder parameters: the paper's, in its own prime
  system (L·d), unchanged (they are nondimensional, and Froude similarity keeps them).
- Dimensions: the paper's full-scale ship (its Table 1): Lpp 320 m, B 58 m, d 20.8 m,
  ∇ 312,600 m³, x_G 11.2 m, D_P 9.86 m, H_R 15.80 m, A_R 112.5 m²; ρ 1025 kg/m³;
  I_zG = m (0.25 Lpp)², carried to midship (pmm's origin): I_z = I_zG + m x_G².
- Wake in drift: C1 = 2.0, C2 = 1.6 (β_P > 0) and 1.1 (β_P < 0), the paper's values for
  the KVLCC2 (not in the reference JSON; also as republished in the open MMG codes).
- Speed: 15.5 kn (7.9739 m/s), Froude similar to the 7 m model at 1.179 m/s.
- Propeller rate: the rate at which the ship holds 15.5 kn straight ahead (SIMMAN's
  protocol), X_P = R: (1 − t_P) ρ n² D⁴ K_T(J) = ½ρ L d U² R′0 with J = U(1 − w_P0)/(nD),
  solved in closed form (K_T is quadratic in J, so the balance is quadratic in n).
- Steering gear: SIMMAN's, 35° and 2.34 °/s.

Usage: python3 scripts/make-kvlcc2-mmg-published.py [OUT]
"""
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REF = os.path.join(ROOT, "..", "shared", "reference", "kvlcc2", "yasukawa2015-mmg-kvlcc2.json")
OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    ROOT, "fixtures", "kvlcc2", "mmg-published.coefficients.json")

LPP, BEAM, DRAFT, VOLUME, XG = 320.0, 58.0, 20.8, 312600.0, 11.2
D_P, H_R, A_R = 9.86, 15.80, 112.5
RHO = 1025.0
KNOT = 1852.0 / 3600.0
U0 = 15.5 * KNOT
C1, C2_PLUS, C2_MINUS = 2.0, 1.6, 1.1


def self_propulsion_rps(ref):
    """n with (1 − t_P) ρ n² D⁴ K_T(J) = ½ρ L d U0² R′0, J = U0 (1 − w_P0)/(n D)."""
    p = ref["propeller"]
    k0, k1, k2 = p["kt_polynomial"]
    ua = U0 * (1.0 - p["wake_fraction_straight"])
    resistance = 0.5 * RHO * LPP * DRAFT * U0 ** 2 * ref["hull"]["R0"]
    # ρD⁴(1−t)(k0 n² + k1 n ua/D + k2 ua²/D²) = R  →  a n² + b n + c = 0.
    s = RHO * D_P ** 4 * (1.0 - p["thrust_deduction"])
    a, b, c = s * k0, s * k1 * ua / D_P, s * k2 * ua ** 2 / D_P ** 2 - resistance
    return (-b + math.sqrt(b * b - 4.0 * a * c)) / (2.0 * a)


def param(value, source):
    return {"value": value, "from": source, "method": "published"}


def main():
    with open(REF) as f:
        ref = json.load(f)
    paper = "Yasukawa & Yoshimura (2015), KVLCC2"
    mass = RHO * VOLUME
    izz = mass * (0.25 * LPP) ** 2 + mass * XG ** 2
    rps = self_propulsion_rps(ref)
    p, r = ref["propeller"], ref["rudder"]
    block = {
        "source": ref["source"],
        "prime": "mmg",
        "hull": {k: param(v, paper) for k, v in ref["hull"].items()},
        "added_mass": {k: param(v, paper) for k, v in ref["added_mass"].items()},
        "propeller": {
            "diameter_m": param(D_P, paper + ", full scale"),
            "xp_over_lpp": param(p["xp_over_lpp"], paper),
            "thrust_deduction": param(p["thrust_deduction"], paper),
            "wake_fraction_straight": param(p["wake_fraction_straight"], paper),
            "c1": param(C1, paper),
            "c2_plus": param(C2_PLUS, paper),
            "c2_minus": param(C2_MINUS, paper),
            "kt_polynomial": p["kt_polynomial"],
            "rps": round(rps, 6),
        },
        "rudder": {
            "area_m2": param(A_R, paper + ", full scale"),
            "height_m": param(H_R, paper + ", full scale"),
            "xR_over_lpp": param(r["xR_over_lpp"], paper),
            "tR": param(r["tR"], paper),
            "aH": param(r["aH"], paper),
            "xH_over_lpp": param(r["xH_over_lpp"], paper),
            "f_alpha": param(r["f_alpha"], paper),
            "epsilon": param(r["epsilon"], paper),
            "kappa": param(r["kappa"], paper),
            "gammaR_minus": param(r["gammaR_minus"], paper),
            "gammaR_plus": param(r["gammaR_plus"], paper),
            "lR_over_lpp": param(r["lR_over_lpp"], paper),
        },
    }
    out = {
        "format": "pmm-coefficients/1",
        "name": "KVLCC2, MMG model of Yasukawa & Yoshimura (2015) at Lpp 320 m",
        "source": "built by scripts/make-kvlcc2-mmg-published.py from "
                  "../shared/reference/kvlcc2/yasukawa2015-mmg-kvlcc2.json",
        "notes": [
            f"propeller rate {rps:.4f} rev/s ({60 * rps:.2f} rpm): the rate at which the ship "
            f"holds 15.5 kn ({U0:.4f} m/s) straight ahead, (1 - t_P) T = R'0 1/2 rho L d U^2",
            "I_z about midship (the origin): m (0.25 Lpp)^2 + m x_G^2",
            "C1 = 2.0, C2 = 1.6 (beta_P > 0), 1.1 (beta_P < 0): the paper's KVLCC2 values",
        ],
        "ship": {"lpp": LPP, "rho": RHO, "mass": mass, "izz": izz, "xg": XG,
                 "beam": BEAM, "draft": DRAFT},
        "reference_speed": round(U0, 6),
        "rudder": {"max_deg": 35.0, "rate_max_degps": 2.34, "time_constant_s": 0.0},
        "derivatives": {},
        "mmg": block,
    }
    with open(OUT, "w") as f:
        json.dump(out, f, indent=2, ensure_ascii=False)
        f.write("\n")


if __name__ == "__main__":
    main()
