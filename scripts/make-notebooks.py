#!/usr/bin/env python3
"""Writes the notebooks in notebooks/ (without outputs) from the cells below.

usage: scripts/make-notebooks.py   (from the repository root)

The notebooks use the `pmm` Python package (`pip install ./python`) and show their
figures inline. scripts/render-notebooks.py executes them and renders the executed ones
to target/notebooks/*.html; .ci/run runs it.
"""
import json
import pathlib

SETUP = '''import os, pathlib, warnings
import polars as pl
import matplotlib.pyplot as plt
import pmm

# The fixtures' paths start at the repository root; the notebook may run from notebooks/.
ROOT = pathlib.Path.cwd()
while not (ROOT / "Cargo.toml").exists() and ROOT != ROOT.parent:
    ROOT = ROOT.parent
os.chdir(ROOT)
SHARED = ROOT.parent / "shared"
plt.rcParams.update({"figure.dpi": 90, "axes.grid": True, "grid.alpha": 0.3})
# pmm's warnings (pmm.PmmWarning subclasses) one line each: the kind and what it means.
warnings.formatwarning = lambda message, category, *args, **kwargs: f"{category.__name__}: {message}\\n"
print("pmm", pmm.__version__)'''

NB1 = [
    ("markdown", """# 1 · Identify derivatives from a PMM campaign, and judge the fits

The bundled campaign of the thesis's offshore supply vessel (OSV): the bare hull at Fn 0.074 (U = 2 m/s), five captive runs — surge, sway, yaw and two combined sway-yaw runs. `scripts/make-fixtures.sh` wrote them from Tab. 6.2, so the right answer is known.

Everything below calls the `pmm` Python package: the numbers are those of the Rust library, the same as the `pmm` command line's."""),
    ("code", SETUP),
    ("markdown", """## What is in a record file?

`pmm.inspect` tells what pmm reads from a file before you write the manifest: the format, the columns (with the units a header states) and their ranges, the sampling, and how many periods of the run's ω the record holds."""),
    ("code", '''rec = pmm.inspect("fixtures/osv-bare/realistic/bare-sway-U2.csv", omega=0.053763)
print(rec)
print(f"{rec.data['samples']} samples, {rec.periods:.2f} periods of ω = 0.053763 rad/s")
rec.columns'''),
    ("markdown", """## Identify

`pmm.identify` fits a third-order Fourier series over the last whole period of each run and solves for the derivatives (single-run method, Tab. 5.5; the combined runs with the pure terms subtracted, Eq. 5.27–5.29). `coefficients` is a polars DataFrame, one row per derivative and configuration."""),
    ("code", '''ident = pmm.identify("fixtures/osv-bare/campaign.json")
ident.coefficients.head(8)'''),
    ("markdown", "Against the thesis's Tab. 6.2 (`../shared/reference/osv-derivatives.csv`, × 1e5) the noise-free campaign comes back to rounding:"),
    ("code", '''thesis = pl.read_csv(SHARED / "reference/osv-derivatives.csv").select("name", pl.col("bare_hull").alias("thesis_x1e5"))
table = (ident.coefficients.select("name", (pl.col("nd") * 1e5).alias("pmm_x1e5"))
         .join(thesis, on="name")
         .with_columns(((pl.col("pmm_x1e5") - pl.col("thesis_x1e5")) / pl.col("thesis_x1e5")).abs().alias("relative_error")))
assert table["relative_error"].max() < 1e-8
print(f"{table.height} derivatives, largest relative error {table['relative_error'].max():.1e}")
table.sort("relative_error", descending=True).head(5)'''),
    ("markdown", """## With noise: standard errors that mean something

The `realistic/` campaign has 1 % noise, a propeller-blade ripple, a start-up transient, kN units and moments about the solver origin. Every derivative now carries a standard error propagated from the Fourier fit. If the errors are honest, (identified − truth) / se scatters like a standard normal: within ±2 for about 95 % of the derivatives."""),
    ("code", '''noisy = pmm.identify("fixtures/osv-bare/realistic/campaign.json")
truth = pmm.read_coefficients("fixtures/osv-bare/truth.coefficients.json").derivatives.select("name", pl.col("nd").alias("truth"))
z = (noisy.coefficients.join(truth, on="name")
     .with_columns(((pl.col("nd") - pl.col("truth")) / pl.col("se")).alias("z")))
fig, ax = plt.subplots(figsize=(10, 3.2))
ax.bar(z["name"], z["z"], color=["tab:red" if abs(v) > 2 else "tab:blue" for v in z["z"]])
for y in (-2, 2):
    ax.axhline(y, color="k", lw=0.8, ls="--")
ax.set_ylabel("(identified − truth) / se")
ax.tick_params(axis="x", rotation=90, labelsize=7)
ax.set_title("realistic campaign: errors in units of their standard error")
plt.show()
share = (z["z"].abs() < 2).mean()
print(f"{share:.0%} of {z.height} derivatives within ±2 se")
assert (z["z"].abs() < 5).all()'''),
    ("markdown", """## Judge the fits

`fits` holds, for every run, the analysed window: the record, its Fourier regression and the identified model evaluated along the run's motion (Fig. 6.17). A regression that misses the record means the Fourier order or the window is wrong; a model that misses the regression means the derivative structure cannot reproduce the run."""),
    ("code", '''def plot_fit(ident, run):
    f = ident.fits[run]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.2), sharex=True)
    for ax, force, unit in zip(axes, "XYN", ["kN", "kN", "kN m"]):
        ax.plot(f["t"], f[f"{force}_record"] / 1e3, ".", ms=2, color="0.55", label="record")
        ax.plot(f["t"], f[f"{force}_model"] / 1e3, lw=2.5, color="tab:orange", label="identified model")
        ax.plot(f["t"], f[f"{force}_regression"] / 1e3, "--", color="tab:blue", label="Fourier regression")
        ax.set_title(force); ax.set_xlabel("t [s]"); ax.set_ylabel(f"{force} [{unit}]")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"run {run}")
    fig.tight_layout()
    plt.show()

for run in ["bare-sway-U2", "bare-sway-yaw-1-U2"]:
    plot_fit(noisy, run)'''),
    ("markdown", "The reconstruction check puts a number on it: RMS of record − model over the window, relative to the record's range, per channel (means removed: the shape only)."),
    ("code", '''rows = noisy.diagnostics("bare")["reconstruction"]
pl.DataFrame({"run": [r["run"] for r in rows],
              **{f"nrms_{c}": [r["nrms_shape"][i] for r in rows] for i, c in enumerate("XYN")}})'''),
    ("markdown", "Physics warnings (too few periods, ω′ outside the ITTC range 0.25–4, an ill-conditioned system, ...) come back with the results, and through Python's `warnings`; this campaign raises none:"),
    ("code", '''print(noisy.warnings or "no warnings")'''),
]

NB2 = [
    ("markdown", """# 2 · With and without the bow tunnel thruster

The OSV was tested twice: bare hull, and with its bow tunnel propeller working (Tab. 6.3). Which derivatives does the thruster change, and what does that do to the forces?"""),
    ("code", SETUP),
    ("code", '''both = pmm.identify("fixtures/osv-both/campaign.json")
print(both.configs)
cmp = pmm.compare(both.models["bare"], both.models["tunnel"])
cmp.table.head(10)'''),
    ("markdown", "Each derivative is ranked by the change of its force contribution at the tests' amplitudes, as a fraction of the channel's amplitude. The working thruster's steady side force and yaw moment (Y0, N0) come first:"),
    ("code", '''top = cmp.table.head(12)
fig, ax = plt.subplots(figsize=(8, 4))
ax.barh(top["name"][::-1], top["force_change"][::-1],
        color=["tab:red" if s else "tab:gray" for s in top["significant"][::-1]])
ax.axvline(cmp.threshold, color="k", ls="--", lw=0.8, label=f"threshold {cmp.threshold:.0%}")
ax.set_xlabel("force change / channel amplitude"); ax.legend()
ax.set_title("tunnel − bare: significant changes in red")
plt.show()
assert cmp.table["name"][0] in ("Y0", "N0")
print("significant:", ", ".join(cmp.significant))'''),
    ("markdown", """## The records themselves

The pure sway runs of both configurations over their analysed window: the thruster shifts the side force and the yaw moment by a constant (Y0, N0) and changes their shape little."""),
    ("code", '''fig, axes = plt.subplots(1, 2, figsize=(11, 3.4))
for config, color in [("bare", "tab:blue"), ("tunnel", "tab:red")]:
    f = both.fits[f"{config}-sway-U2"]
    for ax, force, unit in zip(axes, "YN", ["kN", "kN m"]):
        ax.plot(f["t"] - f["t"][0], f[f"{force}_record"] / 1e3, ".", ms=2, color=color, alpha=0.4)
        ax.plot(f["t"] - f["t"][0], f[f"{force}_model"] / 1e3, color=color, label=config)
        ax.set_xlabel("t − t₀ [s]"); ax.set_ylabel(f"{force} [{unit}]"); ax.set_title(f"pure sway: {force}")
axes[0].legend()
fig.tight_layout(); plt.show()'''),
    ("markdown", """## Force–velocity curves

Y′ and N′ of the pure motions, from the identified polynomials (Y′ = Y0 + Yv v′ + Yvvv v′³ and the like), over the tested range only."""),
    ("code", '''def nd(config, name):
    d = both.models[config].derivatives.filter(pl.col("name") == name)["nd"]
    return d[0] if d.len() else 0.0

import numpy as np
v = np.linspace(-0.35, 0.35, 81)
r = np.linspace(-0.3, 0.3, 81)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for config, ls in [("bare", "-"), ("tunnel", "--")]:
    axes[0].plot(v, nd(config, "Y0") + nd(config, "Yv") * v + nd(config, "Yvvv") * v**3, ls, label=f"Y′ {config}")
    axes[0].plot(v, nd(config, "N0") + nd(config, "Nv") * v + nd(config, "Nvvv") * v**3, ls, label=f"N′ {config}")
    axes[1].plot(r, nd(config, "Y0") + nd(config, "Yr") * r + nd(config, "Yrrr") * r**3, ls, label=f"Y′ {config}")
    axes[1].plot(r, nd(config, "N0") + nd(config, "Nr") * r + nd(config, "Nrrr") * r**3, ls, label=f"N′ {config}")
axes[0].set_xlabel("v′"); axes[1].set_xlabel("r′")
for ax in axes:
    ax.set_ylabel("force′ [−]"); ax.legend(fontsize=8)
fig.suptitle("pure sway (left) and pure yaw (right), bare hull solid, thruster working dashed")
fig.tight_layout(); plt.show()'''),
    ("markdown", "The increment B − A is itself a coefficient set (with the covariance it shares with its parents): added to the bare hull, it gives the tunnel-propeller hull."),
    ("code", '''cmp.increment.derivatives.with_columns(pl.col("nd").abs().alias("size")).sort("size", descending=True).drop("size").head(6)'''),
    ("markdown", """## At rest: the bow thruster holds the heading of a crab

At zero speed the identified hull does not hold (it is an expansion about U0), so the crab runs on the low-speed hull of `fixtures/osv-sim/low-speed.coefficients.json`: cross-flow drag with an assumed C_D (Hoerner's curve), handed over to the identified terms above 0.9 m/s. The bow thruster is a device at its bollard force (Tab. 4.11, λ = 0.68), 30 m forward of G; the azimuth thrusters turn abeam, and the bow thruster's setting holds the heading."""),
    ("code", '''import json
hull = json.load(open("fixtures/osv-sim/hull-bare.coefficients.json"))
bow = pmm.Coefficients(json.dumps({
    "format": "pmm-coefficients/1", "name": "bow thruster (Tab. 4.11)", "ship": hull["ship"],
    "reference_speed": hull["reference_speed"], "derivatives": {},
    "tunnel_thrusters": [{"name": "bow", "x_m": 30.0, "diameter_m": 1.93, "rate_hz": 5.2917,
                          "thrust_ratio": 0.68, "kt_line": [-0.6, 0.98826]}]}))
models = ["fixtures/osv-sim/hull-bare.coefficients.json", bow, "fixtures/osv-sim/thrusters.coefficients.json",
          "fixtures/osv-sim/low-speed.coefficients.json"]
crab = pmm.simulate(models, maneuver="crab", side="starboard", duration=300)
tr, ts = crab.trajectory, crab.tunnel_settings
fig, axes = plt.subplots(1, 3, figsize=(12, 3.2))
axes[0].plot(tr["t"], tr["v"]); axes[0].set_ylabel("v [m/s]")
axes[1].plot(tr["t"], np.degrees(tr["psi"])); axes[1].set_ylabel("ψ [deg]")
axes[2].plot(ts["t"], ts["bow"]); axes[2].set_ylabel("bow thruster setting [−]")
for ax in axes:
    ax.set_xlabel("t [s]")
fig.suptitle("crab to starboard from rest"); fig.tight_layout(); plt.show()
print(next(l for l in crab.lines if l.startswith("crab:")))
assert crab.valid and abs(crab.metrics["heading_max_deg"]) < 1'''),
]

NB3 = [
    ("markdown", """# 3 · Rank, reduce, and turn with the reduced model

Which derivatives matter for a turning circle? Mucha's method (Tab. 6.7) perturbs one derivative at a time, simulates the turn again and weighs the change of advance, tactical and turning diameter (0.4 / 0.4 / 0.2). A reduced model keeps what matters; its turn should stay close to the full model's."""),
    ("code", SETUP),
    ("code", '''HULL = "fixtures/osv-sim/hull.coefficients.json"        # tunnel-propeller hull, Tab. 6.3
AZIMUTH = "fixtures/osv-sim/azimuth.coefficients.json"  # the azimuth thrusters as terms
TURN = dict(rudder=0, trim=False, duration=300)          # the thesis's reference turn: bow thruster on, thrusters amidships
rank = pmm.sensitivity([HULL, AZIMUTH], terms=["Yr", "Yrrr", "Yrdot", "Yrdotrr", "Yrrv", "Yvvr"], perturbation=1.0, **TURN)
rank.table'''),
    ("code", '''fig, ax = plt.subplots(figsize=(7, 3))
t = rank.table.sort("error_percent")
ax.barh(t["name"], t["error_percent"], color=["tab:red" if s else "tab:gray" for s in t["significant"]])
ax.axvline(5, color="k", ls="--", lw=0.8, label="5 % threshold")
ax.set_xlabel("error [%] (derivative doubled)"); ax.legend()
ax.set_title("Y–r derivatives, Tab. 6.7")
plt.show()
assert set(rank.significant) == {"Yrrr", "Yrrv"}  # as in the thesis'''),
    ("markdown", "## Reduce\n\nThe thesis's reduced structure of the hull with a working bow thruster (Eq. 6.12–6.14):"),
    ("code", '''red = pmm.reduce([HULL, AZIMUTH], preset="bow-thruster")
print(f"kept {len(red.kept)}, dropped {len(red.dropped)}")
print("kept:", ", ".join(red.kept))'''),
    ("markdown", "## The reduced model's turn\n\nThe reduced set is a coefficient set in memory; `pmm.simulate` takes it as it takes a file."),
    ("code", '''full = pmm.simulate([HULL, AZIMUTH], **TURN)
reduced = pmm.simulate(red.model, **TURN)
kept = pmm.reduce([HULL, AZIMUTH], preset="bow-thruster", keep=["Yrr", "Nrr"])
reduced_even = pmm.simulate(kept.model, **TURN)
runs = [(full, "full model"), (reduced, "reduced (Eq. 6.12–6.14)"), (reduced_even, "reduced + Yrr, Nrr")]
fig, ax = plt.subplots(figsize=(5.5, 5.5))
for sim, label in runs:
    ax.plot(sim.trajectory["y0"], sim.trajectory["x0"], label=label)
ax.set_aspect("equal"); ax.set_xlabel("y₀ [m] (starboard)"); ax.set_ylabel("x₀ [m]")
ax.legend(); ax.set_title("reference turn, 300 s")
plt.show()
keys = ["advance_l", "tactical_diameter_l", "turning_diameter_l", "drift_deg", "r_prime"]
pl.DataFrame({"measure": keys, **{label: [sim.metrics[k] for k in keys] for sim, label in runs}})'''),
    ("markdown", """The reduced turn is wider. The steady yaw rate r′ of these turns is about 1.1–1.2, four times the largest r′ of the yaw tests (0.3). This far out, terms that the reduced structure drops carry real force; keeping the even terms Y_rr and N_rr (large in the tunnel-propeller hull) moves the turn only a little of the way back (the table above). This fixture carries no validity envelope, and the simulator says that it cannot check the runs against the tests; the sets `pmm.identify` writes carry one (notebook 5 shows a run flagged outside it)."""),
    ("code", '''for sim, label in runs:
    print(f"{label}: {sim.lines[0]}")'''),
]

NB4 = [
    ("markdown", """# 4 · CFD inputs: OpenFOAM, STAR-CCM+ and Parquet

The same OSV campaign as CFD solvers write it: OpenFOAM's `postProcessing/forces` folders (with a restart, and the moment about the solver's CofR) and STAR-CCM+ monitor exports (kN, kN m, one time column per monitor). `pmm.inspect` shows what pmm reads; the identification gives the same derivatives as the plain CSV records."""),
    ("code", SETUP),
    ("markdown", "## OpenFOAM\n\nGiven the run's folder, pmm reads every time folder of the restarts in order, joins them, and moves the moment from the header's centre of rotation to the ship origin:"),
    ("code", '''foam = pmm.inspect("fixtures/formats/openfoam-com/postProcessing/forces/bare-sway-U2/", omega=0.053763)
print(foam)
for f in foam.data["files"]:
    print("read:", f)
for n in foam.data["notes"]:
    print("note:", n)
foam.columns'''),
    ("markdown", "## STAR-CCM+\n\nThe units come from the column headers (kN, kN-m) and are converted to SI:"),
    ("code", '''star = pmm.inspect("fixtures/formats/starccm-xy/bare-sway-U2-xy.csv", omega=0.053763)
print(star)
star.columns'''),
    ("markdown", "## Identify each, and compare with the CSV route"),
    ("code", '''routes = {
    "csv": "fixtures/osv-bare/campaign.json",
    "openfoam": "fixtures/formats/openfoam-com/campaign.json",
    "starccm": "fixtures/formats/starccm-xy/campaign.json",
    "cfx": "fixtures/formats/cfx/campaign.json",
}
ids = {k: pmm.identify(v) for k, v in routes.items()}
table = ids["csv"].coefficients.select("name", pl.col("nd").alias("csv"))
for k in ["openfoam", "starccm", "cfx"]:
    table = table.join(ids[k].coefficients.select("name", pl.col("nd").alias(k)), on="name")
worst = {k: ((table[k] - table["csv"]).abs() / table["csv"].abs().clip(lower_bound=1e-9)).max() for k in ["openfoam", "starccm", "cfx"]}
print("largest relative difference against the CSV route:", {k: f"{v:.1e}" for k, v in worst.items()})
assert max(worst.values()) < 1e-6
table.head(8)'''),
    ("code", '''f = ids["openfoam"].fits["bare-sway-U2"]
fig, ax = plt.subplots(figsize=(9, 3.2))
ax.plot(f["t"], f["N_record"] / 1e3, ".", ms=2, color="0.5", label="OpenFOAM record, moved to the ship origin")
ax.plot(f["t"], f["N_regression"] / 1e3, "--", label="Fourier regression")
ax.plot(f["t"], f["N_model"] / 1e3, label="identified model")
ax.set_xlabel("t [s]"); ax.set_ylabel("N [kN m]"); ax.legend(fontsize=8)
ax.set_title("pure sway, yaw moment")
plt.show()'''),
    ("markdown", "## Parquet\n\nRecords converted to Parquet by polars identify the same derivatives: the format is detected from the extension."),
    ("code", '''import json, tempfile
src = ROOT / "fixtures/osv-tunnel"
manifest = json.loads((src / "campaign.json").read_text())
pq = pathlib.Path(tempfile.mkdtemp(prefix="pmm-parquet-"))
for run in manifest["runs"]:
    name = run["file"].replace(".csv", ".parquet")
    pl.read_csv(src / run["file"]).write_parquet(pq / name)
    run["file"] = name
    run.pop("format", None)
(pq / "campaign.json").write_text(json.dumps(manifest, indent=2))
a = pmm.identify(pq / "campaign.json").coefficients
b = pmm.identify(src / "campaign.json").coefficients
worst = ((a["nd"] - b["nd"]).abs() / b["nd"].abs().clip(lower_bound=1e-9)).max()
print(f"{b.height} derivatives, largest relative difference Parquet vs CSV: {worst:.1e}")
assert worst < 1e-9'''),
]

NB5 = [
    ("markdown", """# 5 · Maneuver uncertainty

The identification's covariance says how well the records determine each derivative; what does it mean for a turning circle? `pmm.uncertainty` draws derivative sets from the joint covariance, simulates each, and summarizes the measures — with bands on the track and a split of the variance by derivative."""),
    ("code", SETUP),
    ("code", '''ident = pmm.identify("fixtures/osv-tunnel/realistic/campaign.json")
hull = ident.models["tunnel"]
print(hull, "— covariance of", hull.covariance.height, "derivatives")
u = pmm.uncertainty([hull, "fixtures/osv-sim/thrusters.coefficients.json"], samples=300, seed=7,
                    rudder=20, trim=False, duration=300)
print(u.summary["counts"])  # the warnings below arrive through Python's warnings module'''),
    ("markdown", "The warnings matter: the turn slows the ship well below the tested speeds, so every number here extrapolates the derivatives beyond the captive tests, and some drawn models cannot do the maneuver at all. The statistics of the usable samples:"),
    ("code", '''u.stats.select("measure", "nominal", "mean", "std", "p2.5", "p97.5", "count")'''),
    ("code", '''band = u.summary["band"]
i = {v: k for k, v in enumerate(band["variables"])}
fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
ax = axes[0]
x, y = i["x₀ [m]"], i["y₀ [m]"]
ax.plot(band["p50"][y], band["p50"][x], color="tab:blue", label="median track")
step = max(1, len(band["t_s"]) // 15)
for k in range(0, len(band["t_s"]), step):
    y0, y1 = band["p2.5"][y][k], band["p97.5"][y][k]
    x0, x1 = band["p2.5"][x][k], band["p97.5"][x][k]
    ax.add_patch(plt.Rectangle((y0, x0), y1 - y0, x1 - x0, fill=False, color="tab:red", lw=0.8,
                               label="95 % range of x₀ and of y₀" if k == 0 else None))
ax.set_aspect("equal"); ax.set_xlabel("y₀ [m]"); ax.set_ylabel("x₀ [m]"); ax.legend(fontsize=8)
ax.set_title(f"track, with the 95 % ranges every {band['t_s'][step] - band['t_s'][0]:.0f} s")
ax = axes[1]
t = band["t_s"]
ax.fill_between(t, band["p2.5"][i["r [deg/s]"]], band["p97.5"][i["r [deg/s]"]], alpha=0.3, label="95 % band")
ax.plot(t, band["p50"][i["r [deg/s]"]], label="median")
ax.set_xlabel("t [s]"); ax.set_ylabel("r [deg/s]"); ax.legend(); ax.set_title("yaw rate")
fig.tight_layout(); plt.show()'''),
    ("code", '''used = u.samples.filter(pl.col("status").is_in(["used", "outside-kept"]))
fig, axes = plt.subplots(1, 2, figsize=(11, 3.4))
for ax, key in zip(axes, ["tactical_diameter_m", "advance_m"]):
    ax.hist(used[key].drop_nulls(), bins=25, color="tab:blue", alpha=0.8)
    ax.axvline(u.stats.filter(pl.col("measure") == key)["nominal"][0], color="k", label="nominal model")
    ax.set_xlabel(key); ax.set_ylabel("samples"); ax.legend()
fig.tight_layout(); plt.show()'''),
    ("markdown", "## Which derivative's uncertainty matters?\n\nThe first-order split of each measure's variance (sensitivity × covariance): where better tests would pay."),
    ("code", '''v = u.variance.filter(pl.col("measure") == "tactical_diameter_m").sort("share", descending=True).head(8)
fig, ax = plt.subplots(figsize=(7, 3))
ax.barh(v["name"][::-1], v["share"][::-1])
ax.set_xlabel("share of the tactical diameter's variance"); plt.show()
v'''),
]


NB6 = [
    ("markdown", """# 6 · From the captive model to the free-running update: the KVLCC2

The MMG model identified from the HMRI component captive tests (`fixtures/kvlcc2/mmg.coefficients.json`) against nine HSVA free-running zig-zags of the model (`fixtures/kvlcc2/free-running.json`, SIMMAN 2008 public data), then the same model updated from those records with the captive model as the prior. Method: `docs/free-running.md`."""),
    ("code", SETUP),
    ("markdown", """## The captive, the published and the updated models on the records

Each record is carried to the models' scale (λ = 45.7) and simulated on its own rudder history from its own approach; the overshoots are read off the record and off each model by one rule. The updated model learnt from these same records: its row is in-sample (the leave-one-out below is not)."""),
    ("code", '''models = ["fixtures/kvlcc2/mmg.coefficients.json", "fixtures/kvlcc2/mmg-published.coefficients.json",
          "fixtures/kvlcc2/mmg-free.coefficients.json"]
v = pmm.validate(models, "fixtures/kvlcc2/free-running.json")
v.summary.select("record", "model", "overshoot1_deg_measured", "overshoot1_deg_predicted",
                 "overshoot2_deg_measured", "overshoot2_deg_predicted", "rms_psi_deg", "position_error_l")'''),
    ("code", '''names = ["mmg", "mmg-published", "mmg-free"]
fig, ax = plt.subplots(figsize=(5.5, 5))
for i, (model, marker) in enumerate(zip(names, ["o", "s", "^"])):
    rows = v.summary.filter(pl.col("model") == model)
    for k, fill in [(1, True), (2, False)]:
        ax.scatter(rows[f"overshoot{k}_deg_measured"], rows[f"overshoot{k}_deg_predicted"], marker=marker,
                   color=f"C{i}" if fill else "none", edgecolors=f"C{i}", label=f"{model}, overshoot {k}")
ax.plot([0, 25], [0, 25], "k-", lw=0.8)
ax.set(xlabel="measured [deg]", ylabel="predicted [deg]", xlim=(0, 25), ylim=(0, 25),
       title="HSVA zig-zags: overshoots")
ax.legend(fontsize=7)
plt.show()'''),
    ("markdown", """## The update

An extended Kalman filter with the prior as the process model and the track as the measurements, a Rauch–Tung–Striebel smoother, the force residual of the equations of motion at every sample, and a maximum a posteriori fit. The manifest names what to estimate (the asymmetric terms, the borrowed r terms, R′0) and widens the captive neutral angle's se to 1.5°."""),
    ("code", '''up = pmm.update_free("fixtures/kvlcc2/free-running.json")
up.parameters.filter(pl.col("estimated")).select("name", "prior", "prior_se", "posterior", "posterior_se",
                                                 "shift_prior_sigma", "posterior_over_prior_se")'''),
    ("markdown", "Each record predicted by the model updated without it, against the captive prior (RMS heading error over the record):"),
    ("code", '''up.left_out'''),
    ("markdown", "The smoothed yaw rate and its rate on the 20°/5° zig-zag (model scale), with the smoother's ±2 σ:"),
    ("code", '''import math
s = up.smoothed["hsva-zigzag-20-05"]
deg = 180 / math.pi
fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
for ax, (col, label) in zip(axes, [("r", "r [deg/s]"), ("rdot", "ṙ [deg/s²]")]):
    ax.plot(s["t"], s[col] * deg, lw=1)
    ax.fill_between(s["t"], (s[col] - 2 * s[col + "_sd"]) * deg, (s[col] + 2 * s[col + "_sd"]) * deg, alpha=0.3)
    ax.set_ylabel(label)
axes[-1].set_xlabel("t [s]")
plt.show()'''),
]


def notebook(cells):
    return {
        "cells": [
            {
                "cell_type": kind,
                "id": f"cell-{k}",
                "metadata": {},
                "source": text.splitlines(keepends=True),
                **({"outputs": [], "execution_count": None} if kind == "code" else {}),
            }
            for k, (kind, text) in enumerate(cells)
        ],
        "metadata": {
            "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
            "language_info": {"name": "python"},
        },
        "nbformat": 4,
        "nbformat_minor": 5,
    }


NB7 = [
    ("markdown", """# 7 · Plan a campaign before the tank or the CFD runs

The README's first campaign leaves the OSV's 30° turn far outside what it tested: the turn reaches r′ 3.9× the largest r′ of its yaw runs. `pmm.plan` designs, before any run, the campaign that covers the turn: from a prior model (here the thesis's tunnel-propeller derivatives), the maneuver, the facility (a 250 m towing tank with a 1:15 model; the prior is carried to the model's scale) and the noise expected. Then it predicts what the campaign will buy: each derivative's standard error (a Monte Carlo of virtual campaigns, each identified) and the turn's 95 % bands."""),
    ("code", SETUP),
    ("code", '''plan = pmm.plan("fixtures/plan/osv-tunnel.plan.json", campaigns=20, band_samples=200)
print(plan)
plan.runs.head(8)'''),
    ("markdown", """## The envelope: what the turn reaches, what the runs cover

The prior's 30° turn is simulated; its v′–r′ path (prime system of U0) is the motion the identified model must hold. The planned sway, yaw and combined runs reach the dashed box (the envelope with a 10 % margin); the bundled campaign's runs reach the dotted one."""),
    ("code", '''reach = plan.data["reach"][0]
path = reach["path"]
t = plan.data["target"]
check = pmm.plan("fixtures/plan/osv-tunnel.plan.json", campaigns=0, check="fixtures/osv-tunnel/campaign.json").check
tested = {v["variable"]: v["tested"] for v in check["maneuvers"][0]["variables"]}
fig, ax = plt.subplots(figsize=(6, 4.5))
ax.plot([p[0] for p in path], [p[1] for p in path], label="the prior's 30° turn")
ax.add_patch(plt.Rectangle((-t["v"], -t["r"]), 2 * t["v"], 2 * t["r"], fill=False, ls="--", label="the plan covers"))
v0, r0 = tested["v′"][1], tested["r′ = rL/U0"][1]
ax.add_patch(plt.Rectangle((-v0, -r0), 2 * v0, 2 * r0, fill=False, ls=":", color="C3", label="the bundled campaign tested"))
ax.set_xlabel("v′ = v/U0"); ax.set_ylabel("r′ = rL/U0"); ax.legend(loc="lower left"); ax.autoscale_view()
for m in check["maneuvers"]:
    print(m["maneuver"], "covered by the bundled campaign:", all(v["covered"] for v in m["variables"]))
print(len(check["add"]), "planned runs it lacks")
plt.show()'''),
    ("markdown", """## The predicted standard errors

Per derivative, the mean se the identifications of the virtual campaigns report, against the spread of their estimates: the two agree (within the sampling error of 20 campaigns), which is what makes the prediction worth reading. Below, the 66 derivatives of the prior, relative to their values."""),
    ("code", '''q = plan.quality.filter(pl.col("prior") != 0).with_columns((pl.col("se") / pl.col("prior").abs()).alias("relative_se")).sort("relative_se", descending=True)
fig, ax = plt.subplots(figsize=(9, 3.5))
ax.bar(q["term"].head(25).to_list(), q["relative_se"].head(25).to_list())
ax.set_ylabel("predicted se / |value|"); ax.set_yscale("log"); plt.xticks(rotation=90); plt.tight_layout()
fig, ax = plt.subplots(figsize=(4.5, 4))
ax.loglog(plan.quality["spread"], plan.quality["se"], ".")
lim = [plan.quality["spread"].min(), plan.quality["spread"].max()]
ax.plot(lim, lim, "k--", lw=0.8); ax.set_xlabel("spread over the campaigns"); ax.set_ylabel("predicted se")
plt.show()'''),
    ("markdown", """## The bands on the turn

The prior drawn from the virtual campaigns' covariance, through the same 30° turn: each measure's 95 % band after the planned campaign, and the derivatives whose uncertainty matters most."""),
    ("code", '''print(plan.bands)
for b in plan.data["bands"]:
    print(b["maneuver"], b["headline"], [(name, round(share, 3)) for name, share in b["ranking"][:5]])'''),
    ("markdown", """## A design for a run budget

With `run_budget` in the plan, `pmm.plan` searches the design of that many runs that makes the tactical diameter most certain, against the naive grid of the same number of runs (one amplitude per test at the PMM's limits). Both are then confirmed by virtual campaigns the search did not use, each identified set simulated through the turn."""),
    ("code", '''budget = pmm.plan("fixtures/plan/osv-tunnel-budget.plan.json", campaigns=20, band_samples=0)
o = budget.optimised
for name in ("naive", "chosen"):
    d = o[name]
    m = d["measures"][0]
    print(f"{name:7s} {m['measure']}: predicted se {m['predicted_se']:.3f}, RMS error {m['rms_error']:.3f} over 20 campaigns")
fig, ax = plt.subplots(figsize=(5, 3))
ax.bar(["naive grid", "chosen design"], [o["naive"]["measures"][0]["rms_error"], o["chosen"]["measures"][0]["rms_error"]])
ax.set_ylabel("tactical diameter RMS error [m]")
plt.show()'''),
    ("markdown", """## An MMG prior: the KVLCC2

For a prior with an `mmg` block the plan lists the static captive tests the component identification needs over what the maneuvers reach, says which of them the HMRI table already holds, and adds the yaw and sway-yaw runs it lacks."""),
    ("code", '''kv = pmm.plan("fixtures/plan/kvlcc2-mmg.plan.json", campaigns=0)
print(kv.statics.group_by("kind", "held").len().sort("kind", "held"))
kv.runs'''),
]

NOTEBOOKS = [
    ("01-identify.ipynb", NB1),
    ("02-with-without-thruster.ipynb", NB2),
    ("03-rank-reduce-turn.ipynb", NB3),
    ("04-cfd-inputs.ipynb", NB4),
    ("05-uncertainty.ipynb", NB5),
    ("06-free-running.ipynb", NB6),
    ("07-plan.ipynb", NB7),
]


def main():
    out = pathlib.Path("notebooks")
    out.mkdir(exist_ok=True)
    names = {n for n, _ in NOTEBOOKS}
    for old in out.glob("*.ipynb"):
        if old.name not in names:
            old.unlink()
    for name, cells in NOTEBOOKS:
        (out / name).write_text(json.dumps(notebook(cells), indent=1, ensure_ascii=False) + "\n")


if __name__ == "__main__":
    main()
