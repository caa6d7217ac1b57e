#!/usr/bin/env python3
"""Writes the notebooks in notebooks/ (without outputs) from the cells below.

usage: scripts/make-notebooks.py   (from the repository root)
The notebooks call the `pmm` binary ($PMM_BIN, else target/release/pmm or
target/debug/pmm) and read its JSON/CSV outputs with polars; tests/notebooks.rs
executes them.
"""
import json
import pathlib

SETUP = '''import json, os, pathlib, subprocess, tempfile
import polars as pl
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

# The repository root (the notebooks run from notebooks/ or from the root).
ROOT = pathlib.Path.cwd()
if not (ROOT / "Cargo.toml").exists():
    ROOT = ROOT.parent
CANDIDATES = [ROOT / "target/release/pmm", ROOT / "target/debug/pmm"]
PMM = os.environ.get("PMM_BIN") or next((str(p) for p in CANDIDATES if p.exists()), None)
assert PMM, "build pmm first: cargo build --release"
OUT = pathlib.Path(tempfile.mkdtemp(prefix="pmm-notebook-"))

def pmm(*args):
    """Runs pmm from the repository root; returns stdout, raises with stderr."""
    r = subprocess.run([PMM, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"pmm {' '.join(map(str, args))} failed ({r.returncode}):\\n{r.stderr}")
    return r.stdout

print(pmm("--version"))'''

NB1 = [
    ("markdown", """# 1 · Identify derivatives from a PMM campaign

This notebook walks through the bundled campaign of the offshore supply vessel (OSV) of the thesis: the bare hull at Fn 0.074 (U = 2 m/s), five captive runs (surge, sway, yaw and two combined sway-yaw runs) that `scripts/make-fixtures.sh` wrote from Tab. 6.2.

We call the `pmm` binary and read what it writes with polars."""),
    ("code", SETUP),
    ("markdown", """## What is in a record file?

`pmm inspect` tells what pmm reads from a file before you write the manifest: format, columns (with the units a CFD header states), sampling and how many periods of the run's ω it holds."""),
    ("code", 'print(pmm("inspect", "fixtures/osv-bare/realistic/bare-sway-U2.csv", "--omega", "0.053763"))'),
    ("markdown", """## Identify

`pmm identify` fits a third-order Fourier series over the last whole period of each run and solves for the derivatives (single-run method, Tab. 5.5; the combined runs with the pure terms subtracted, Eq. 5.27–5.29). It prints the table in the layout of Tab. 6.2 and writes a coefficient file per configuration."""),
    ("code", 'print(pmm("identify", "fixtures/osv-bare/campaign.json", "--out", OUT / "bare"))'),
    ("markdown", "The coefficient file holds every derivative, nondimensional (`nd`), in SI and with its standard error. Against the thesis's Tab. 6.2 (`../shared/reference/osv-derivatives.csv`, × 1e5) the noise-free fixture comes back to rounding:"),
    ("code", '''coef = json.loads((OUT / "bare/bare.coefficients.json").read_text())
ident = pl.DataFrame({"name": list(coef["derivatives"]), "pmm_x1e5": [d["nd"] * 1e5 for d in coef["derivatives"].values()]})
thesis = pl.read_csv(ROOT.parent / "shared/reference/osv-derivatives.csv").select("name", pl.col("bare_hull").alias("thesis_x1e5"))
table = ident.join(thesis, on="name").with_columns(
    ((pl.col("pmm_x1e5") - pl.col("thesis_x1e5")) / pl.col("thesis_x1e5")).abs().alias("relative_error"))
print(table.sort("relative_error", descending=True).head(8))
assert table["relative_error"].max() < 1e-8
print(f"{table.height} derivatives, largest relative error {table['relative_error'].max():.1e}")'''),
    ("markdown", """## With noise: uncertainty

The `realistic/` campaign has 1 % noise, a propeller-blade ripple, a start-up transient, kN units and moments about the solver origin. Every derivative now carries a standard error propagated from the Fourier fit; the errors against the truth stay within a few standard errors."""),
    ("code", '''pmm("identify", "fixtures/osv-bare/realistic/campaign.json", "--out", OUT / "realistic")
noisy = json.loads((OUT / "realistic/bare.coefficients.json").read_text())["derivatives"]
truth = json.loads((ROOT / "fixtures/osv-bare/truth.coefficients.json").read_text())["derivatives"]
z = pl.DataFrame({"name": list(noisy),
                  "z": [(noisy[n]["nd"] - truth[n]["nd"]) / noisy[n]["se"] for n in noisy]})
print(z.sort(pl.col("z").abs(), descending=True).head(5))
fig, ax = plt.subplots(figsize=(9, 3))
ax.bar(range(z.height), z["z"])
ax.axhline(2, color="k", lw=0.8); ax.axhline(-2, color="k", lw=0.8)
ax.set_xlabel("derivative"); ax.set_ylabel("(identified − truth) / se")
fig.savefig(OUT / "z.png", dpi=80)
assert (z["z"].abs() < 5).all()'''),
    ("markdown", """## Inspect a fit

`<config>.diagnostics.json` holds each run's Fourier series (`A0, A1, B1, …` in the form A0 + Σ Ak cos kωt + Bk sin kωt, phase zero where the velocity peaks), its standard errors and the residual. Here the record of the sway run against its fit over the analysed period."""),
    ("code", '''import math
diag = json.loads((OUT / "realistic/bare.diagnostics.json").read_text())
run = next(r for r in diag["runs"] if r["id"] == "bare-sway-U2")
w = run["omega"]
rec = pl.read_csv(ROOT / "fixtures/osv-bare/realistic/bare-sway-U2.csv")
t = rec["time [s]"].to_numpy()
period = 2 * math.pi / w
last = rec.filter(pl.col("time [s]") >= t[-1] - period)
series = run["channels"]["Y"]["series"]
print("Y series keys:", list(series))'''),
    ("code", '''def evaluate(series, w, t):
    a0 = series["a0"]; a = series["a"]; b = series["b"]
    return [a0 + sum(a[k] * math.cos((k + 1) * w * ti) + b[k] * math.sin((k + 1) * w * ti) for k in range(len(a))) for ti in t]
tt = last["time [s]"].to_list()
fit = evaluate(series, w, tt)
fig, ax = plt.subplots(figsize=(8, 3))
ax.plot(tt, [y * 1e3 for y in last["Fy"].to_list()], ".", ms=2, label="record (kN → N)")
ax.plot(tt, fit, label="Fourier fit [N]")
ax.set_xlabel("t [s]"); ax.legend()
fig.savefig(OUT / "fit.png", dpi=80)
rms = math.sqrt(sum((y * 1e3 - f) ** 2 for y, f in zip(last["Fy"].to_list(), fit)) / len(fit))
print(f"RMS of record − fit: {rms:.0f} N, residual_rms in the diagnostics: {run['channels']['Y']['residual_rms']:.0f} N")'''),
]

NB2 = [
    ("markdown", """# 2 · Compare, rank, simulate

The OSV with and without its bow tunnel propeller working: which derivatives the thruster changes, which of them matter for a turning circle (Mucha's method, Tab. 6.7), and the turning circle itself with the two stern azimuth thrusters. Records can also come as Parquet; the last part shows that route."""),
    ("code", SETUP),
    ("markdown", "## Compare the two configurations\n\n`pmm compare` on a campaign with both configurations ranks every derivative by the change of its force contribution at the tests' amplitudes."),
    ("code", '''print(pmm("compare", "fixtures/osv-both/campaign.json", "--out", OUT / "cmp", "--top", "8"))
cmp = pl.read_csv(OUT / "cmp/comparison.csv")
top = cmp.sort("force_change", descending=True).head(10)
fig, ax = plt.subplots(figsize=(8, 3))
ax.barh(top["name"].to_list()[::-1], top["force_change"].to_list()[::-1])
ax.set_xlabel("force change / channel amplitude")
fig.savefig(OUT / "compare.png", dpi=80)
assert top["name"][0] in ("Y0", "N0")  # the working thruster's steady side force comes first'''),
    ("markdown", "## Rank the Y–r derivatives (Tab. 6.7)\n\nEach derivative is doubled in turn and the thesis's reference turn (bow thruster on, azimuth thrusters amidships, 5 minutes) simulated again; the error weighs the change of advance, tactical and turning diameter 0.4/0.4/0.2."),
    ("code", '''pmm("sensitivity", "fixtures/osv-sim/hull.coefficients.json", "fixtures/osv-sim/azimuth.coefficients.json",
    "--terms", "Yr,Yrrr,Yrdot,Yrdotrr,Yrrv,Yvvr", "--perturbation", "1.0",
    "--rudder", "0", "--no-trim", "--duration", "300", "--out", OUT / "sens")
sens = pl.read_csv(OUT / "sens/sensitivity.csv")
print(sens.select("name", "advance_over_lpp", "tactical_diameter_over_lpp", "turning_diameter_over_lpp", "error_percent", "significant"))
assert set(sens.filter(pl.col("significant"))["name"]) == {"Yrrr", "Yrrv"}  # as in the thesis'''),
    ("markdown", "## A turning circle with the azimuth thrusters\n\nBoth thrusters steered 30° to port (δ = −30°) with the cross-flow reduction c1 = 0.45, c2 = 0.75 (Eq. 6.27–6.28), 5 minutes."),
    ("code", '''print(pmm("simulate", "fixtures/osv-sim/hull.coefficients.json", "fixtures/osv-sim/thrusters.coefficients.json",
          "--rudder", "30", "--side", "starboard", "--crossflow", "0.45,0.75", "--no-trim", "--duration", "300",
          "--out", OUT / "sim"))
traj = pl.read_csv(OUT / "sim/trajectory.csv")
metrics = json.loads((OUT / "sim/metrics.json").read_text())
fig, ax = plt.subplots(figsize=(5, 5))
ax.plot(traj["y0"], traj["x0"])
ax.set_aspect("equal"); ax.set_xlabel("y0 [m]"); ax.set_ylabel("x0 [m]")
ax.set_title(f"tactical diameter {metrics['tactical_diameter_l']:.2f} L")
fig.savefig(OUT / "track.png", dpi=80)
print({k: round(metrics[k], 3) for k in ("advance_l", "tactical_diameter_l", "turning_diameter_l", "drift_deg")})'''),
    ("markdown", "## Records as Parquet\n\nThe same campaign with its records converted to Parquet by polars identifies the same derivatives."),
    ("code", '''src = ROOT / "fixtures/osv-tunnel"
manifest = json.loads((src / "campaign.json").read_text())
pq = OUT / "parquet"; pq.mkdir()
for run in manifest["runs"]:
    df = pl.read_csv(src / run["file"])
    name = run["file"].replace(".csv", ".parquet")
    df.write_parquet(pq / name)
    run["file"] = name
    run.pop("format", None)  # detected from the extension
(pq / "campaign.json").write_text(json.dumps(manifest, indent=2))
pmm("identify", pq / "campaign.json", "--out", pq / "out")
a = json.loads((pq / "out/tunnel.coefficients.json").read_text())["derivatives"]
pmm("identify", src / "campaign.json", "--out", OUT / "csv")
b = json.loads((OUT / "csv/tunnel.coefficients.json").read_text())["derivatives"]
worst = max(abs(a[n]["nd"] - b[n]["nd"]) / max(abs(b[n]["nd"]), 1e-9) for n in b)
print(f"{len(b)} derivatives, largest relative difference Parquet vs CSV: {worst:.1e}")
assert worst < 1e-9'''),
]


def notebook(cells):
    return {
        "cells": [
            {
                "cell_type": kind,
                "metadata": {},
                "source": text.splitlines(keepends=True),
                **({"outputs": [], "execution_count": None} if kind == "code" else {}),
            }
            for kind, text in cells
        ],
        "metadata": {
            "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
            "language_info": {"name": "python"},
        },
        "nbformat": 4,
        "nbformat_minor": 5,
    }


def main():
    out = pathlib.Path("notebooks")
    out.mkdir(exist_ok=True)
    for name, cells in [("01-identify.ipynb", NB1), ("02-compare-rank-simulate.ipynb", NB2)]:
        (out / name).write_text(json.dumps(notebook(cells), indent=1, ensure_ascii=False) + "\n")


if __name__ == "__main__":
    main()
