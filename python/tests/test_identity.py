"""The package and the CLI are one library: the same numbers, bit for bit."""

import json

import polars as pl
import pytest

import pmm


def test_identify_is_bit_identical_to_the_cli(cli, tmp_path):
    status, _, err = cli("identify", "fixtures/osv-tunnel/realistic/campaign.json", "--out", tmp_path / "cli")
    assert status == 0, err
    ident = pmm.identify("fixtures/osv-tunnel/realistic/campaign.json")
    written = ident.write(tmp_path / "py")
    assert len(written) == 2
    for p in written:
        # The files themselves, byte for byte ...
        assert p.read_bytes() == (tmp_path / "cli" / p.name).read_bytes(), p.name
    # ... and every number the package returns.
    file = json.loads((tmp_path / "cli/tunnel.coefficients.json").read_text())
    frame = ident.coefficients.filter(pl.col("config") == "tunnel")
    assert frame["name"].to_list() == list(file["derivatives"])
    for row in frame.iter_rows(named=True):
        d = file["derivatives"][row["name"]]
        assert row["nd"] == d["nd"] and row["si"] == d["si"] and row["se"] == d["se"], row["name"]
    cov = ident.covariance["tunnel"]
    names = file["covariance"]["names"]
    assert cov["name"].to_list() == names
    for j, n in enumerate(names):
        assert cov[n].to_list() == [r[j] for r in file["covariance"]["matrix"]]


def test_simulate_is_bit_identical_to_the_cli(cli, tmp_path):
    models = ["fixtures/osv-sim/hull.coefficients.json", "fixtures/osv-sim/thrusters.coefficients.json"]
    args = ["--rudder", "30", "--crossflow", "0.45,0.75", "--no-trim", "--duration", "300"]
    status, out, err = cli("simulate", *models, *args, "--out", tmp_path / "cli")
    assert status == 0, err
    sim = pmm.simulate(models, rudder=30, crossflow=(0.45, 0.75), trim=False, duration=300)
    csv = pl.read_csv(tmp_path / "cli/trajectory.csv")
    assert csv.columns == sim.trajectory.columns == pmm.TRAJECTORY_COLUMNS
    assert sim.trajectory.equals(csv), "trajectory differs from trajectory.csv"
    for c in csv.columns:  # equals() is value equality; compare the bits as well
        assert sim.trajectory[c].to_list() == csv[c].to_list()
    assert sim.metrics == json.loads((tmp_path / "cli/metrics.json").read_text())
    assert sim.lines == out.splitlines()
    assert sim.valid


def test_a_crab_is_bit_identical_to_the_cli_and_warns_of_its_low_speed_hull(cli, tmp_path):
    bow = tmp_path / "bow.coefficients.json"
    status, _, err = cli("thruster", "tunnel", "--diameter", "1.93", "--rate", "5.2917", "--lambda", "0.68",
                         "--kt-line", "-0.6,0.98826", "--x", "30",
                         "--ship", "fixtures/osv-sim/hull-bare.coefficients.json", "--out", bow)
    assert status == 0, err
    models = ["fixtures/osv-sim/hull-bare.coefficients.json", str(bow),
              "fixtures/osv-sim/thrusters.coefficients.json", "fixtures/osv-sim/low-speed.coefficients.json"]
    status, out, err = cli("simulate", *models, "--maneuver", "crab", "--side", "port", "--heading-period", "45",
                           "--duration", "200", "--out", tmp_path / "cli")
    assert status == 0, err
    with pytest.warns(pmm.SimulationWarning) as caught:
        sim = pmm.simulate(models, maneuver="crab", side="port", heading_period=45, duration=200)
    assert [w.message.kind for w in caught] == ["low-speed"]
    csv = pl.read_csv(tmp_path / "cli/trajectory.csv")
    for c in csv.columns:
        assert sim.trajectory[c].to_list() == csv[c].to_list()
    assert sim.metrics == json.loads((tmp_path / "cli/metrics.json").read_text())
    assert sim.lines == out.splitlines()
    assert sim.metrics["maneuver"] == "crab" and sim.metrics["crab_speed_m_s"] > 0.5
    assert sim.tunnel_settings.columns == ["t", "bow"]
    assert sim.tunnel_settings["bow"][-1] == sim.metrics["hold_setting_end"]
    assert sim.tunnel_settings["bow"][-1] < 0  # to port: the bow thruster reversed


def test_a_simulation_written_by_the_package_is_the_cli_s_file(cli, tmp_path):
    m = "fixtures/mariner/mariner.coefficients.json"
    status, _, err = cli("simulate", m, "--maneuver", "zigzag", "--rudder", "10", "--duration", "200",
                         "--out", tmp_path / "cli")
    assert status == 0, err
    pmm.simulate(m, maneuver="zigzag", rudder=10, duration=200, out=tmp_path / "py")
    for name in ("trajectory.csv", "metrics.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_an_identified_model_in_memory_simulates_as_its_file(tmp_path):
    ident = pmm.identify("fixtures/osv-tunnel/campaign.json")
    ident.write(tmp_path)
    extra = "fixtures/osv-sim/thrusters.coefficients.json"
    opts = dict(rudder=20, trim=False, duration=120)
    a = pmm.simulate([ident.models["tunnel"], extra], **opts)
    b = pmm.simulate([tmp_path / "tunnel.coefficients.json", extra], **opts)
    assert a.trajectory.equals(b.trajectory) and a.metrics == b.metrics


def test_sensitivity_and_compare_are_the_cli_s(cli, tmp_path):
    models = ["fixtures/osv-sim/hull.coefficients.json", "fixtures/osv-sim/azimuth.coefficients.json"]
    status, _, err = cli("sensitivity", *models, "--terms", "Yr,Yrrr,Yrrv", "--perturbation", "1.0",
                         "--rudder", "0", "--no-trim", "--duration", "300", "--out", tmp_path / "sens")
    assert status == 0, err
    rk = pmm.sensitivity(models, terms=["Yr", "Yrrr", "Yrrv"], perturbation=1.0, rudder=0, trim=False, duration=300)
    assert rk.data == json.loads((tmp_path / "sens/sensitivity.json").read_text())
    assert set(rk.significant) == {"Yrrr", "Yrrv"}  # Tab. 6.7

    k = "fixtures/kvlcc2/mmg-published.coefficients.json"
    status, _, err = cli("sensitivity", k, "--maneuver", "spiral", "--terms", "mmg.hull.Nv,mmg.hull.Nr",
                         "--out", tmp_path / "spiral")
    assert status == 0, err
    rk = pmm.sensitivity(k, terms=["mmg.hull.Nv", "mmg.hull.Nr"], maneuver="spiral")
    assert rk.data == json.loads((tmp_path / "spiral/sensitivity.json").read_text())
    assert rk.measure == "loop_width_deg" and rk.significant[0] == "mmg.hull.Nv"

    status, _, err = cli("identify", "fixtures/osv-both/campaign.json", "--out", tmp_path / "both")
    assert status == 0, err
    a, b = tmp_path / "both/bare.coefficients.json", tmp_path / "both/tunnel.coefficients.json"
    status, _, err = cli("compare", a, b, "--out", tmp_path / "cmp")
    assert status == 0, err
    c = pmm.compare(a, b, out=tmp_path / "cmp-py")
    for name in ("comparison.csv", "increment.coefficients.json"):
        assert (tmp_path / "cmp-py" / name).read_bytes() == (tmp_path / "cmp" / name).read_bytes(), name
    assert c.table["name"][0] in ("Y0", "N0")


def test_reduce_and_uncertainty_are_the_cli_s(cli, tmp_path):
    models = ["fixtures/osv-sim/hull.coefficients.json", "fixtures/osv-sim/azimuth.coefficients.json"]
    status, _, err = cli("reduce", *models, "--preset", "bow-thruster", "--keep", "Yvdot", "--out", tmp_path / "red")
    assert status == 0, err
    r = pmm.reduce(models, preset="bow-thruster", keep=["Yvdot"])
    assert r.model.data == json.loads((tmp_path / "red/reduced.coefficients.json").read_text())
    assert "Yvdot" in r.kept

    m = "fixtures/mariner/mariner.coefficients.json"
    status, _, err = cli("uncertainty", m, "--assume-se", "0.05", "--samples", "24", "--duration", "300",
                         "--out", tmp_path / "unc")
    assert status == 0, err
    u = pmm.uncertainty(m, assume_se=0.05, samples=24, duration=300)
    assert u.summary == json.loads((tmp_path / "unc/uncertainty.json").read_text())
    assert u.samples.equals(pl.read_csv(tmp_path / "unc/samples.csv"))
    assert u.variance.equals(pl.read_csv(tmp_path / "unc/variance.csv"))
    # The same seed gives the same draws, whatever the thread count.
    v = pmm.uncertainty(m, assume_se=0.05, samples=24, duration=300, threads=1)
    assert v.summary == u.summary


def test_inspect_is_the_cli_s_json(cli):
    f = "fixtures/formats/starccm-xy/bare-sway-U2-xy.csv"
    status, out, err = cli("inspect", f, "--omega", "0.053763", "--json")
    assert status == 0, err
    i = pmm.inspect(f, omega=0.053763)
    assert i.data == json.loads(out)
    assert i.format == "starccm"


def test_a_bootstrap_study_is_the_cli_s(cli, tmp_path):
    camp = "fixtures/osv-tunnel/realistic/campaign.json"
    thr = "fixtures/osv-sim/thrusters.coefficients.json"
    status, _, err = cli("uncertainty", thr, "--method", "bootstrap", "--campaign", camp, "--samples", "12",
                         "--rudder", "20", "--no-trim", "--duration", "200", "--no-ranking", "--out", tmp_path)
    assert status == 0, err
    u = pmm.uncertainty(thr, method="bootstrap", campaign=camp, samples=12, rudder=20, trim=False,
                        duration=200, ranking=False)
    assert u.summary == json.loads((tmp_path / "uncertainty.json").read_text())
    assert u.summary["method"] == "bootstrap"
    assert u.samples.equals(pl.read_csv(tmp_path / "samples.csv"))


def test_a_coefficient_set_in_memory_writes_the_identified_file(tmp_path):
    ident = pmm.identify("fixtures/osv-both/campaign.json")
    ident.write(tmp_path / "cli")
    for config, model in ident.models.items():
        p = model.write(tmp_path / f"{config}.json")
        assert p.read_bytes() == (tmp_path / "cli" / f"{config}.coefficients.json").read_bytes()
        again = pmm.read_coefficients(p)
        assert again.data == model.data and again.path == p


def test_a_maneuver_from_an_initial_state_is_the_cli_s(cli, tmp_path):
    m = "fixtures/mariner/mariner.coefficients.json"
    status, _, err = cli("simulate", m, "--initial", "6,0.3,-0.2", "--duration", "60", "--out", tmp_path)
    assert status == 0, err
    sim = pmm.simulate(m, initial=(6, 0.3, -0.2), duration=60)
    assert sim.trajectory.equals(pl.read_csv(tmp_path / "trajectory.csv"))
    assert sim.trajectory["u"][0] == 6.0


def test_an_mmg_model_simulates_as_the_cli_does(cli, tmp_path):
    """The MMG model family through Python: the published KVLCC2 (an `mmg` block, no
    derivatives) turns as the CLI turns it, bit for bit, at AD and TD ≈ 3.1 L."""
    models = ["fixtures/kvlcc2/mmg-published.coefficients.json"]
    args = ["--rudder", "35", "--duration", "1500", "--step", "0.5"]
    status, out, err = cli("simulate", *models, *args, "--out", tmp_path / "cli")
    assert status == 0, err
    sim = pmm.simulate(models, rudder=35, duration=1500, step=0.5)
    csv = pl.read_csv(tmp_path / "cli/trajectory.csv")
    for c in csv.columns:
        assert sim.trajectory[c].to_list() == csv[c].to_list()
    assert sim.metrics == json.loads((tmp_path / "cli/metrics.json").read_text())
    assert 2.8 < sim.metrics["tactical_diameter_l"] < 3.4
    assert sim.valid


def test_tank_records_identify_and_inspect_as_the_cli_does(cli, tmp_path):
    # TDMS and MAT records, strut channels, zero readings, measured motion.
    status, _, err = cli("identify", "fixtures/tank-pmm/campaign.json", "--out", tmp_path / "cli")
    assert status == 0, err
    ident = pmm.identify("fixtures/tank-pmm/campaign.json")
    for p in ident.write(tmp_path / "py"):
        assert p.read_bytes() == (tmp_path / "cli" / p.name).read_bytes(), p.name
    diag = json.loads((tmp_path / "py/bare.diagnostics.json").read_text())
    assert all(r["measured_motion"]["used"] for r in diag["runs"])
    for f, fmt in [("fixtures/tank-pmm/bare-yaw-U2.tdms", "tdms"), ("fixtures/tank-pmm/bare-sway-yaw-1-U2.mat", "mat")]:
        status, out, err = cli("inspect", f, "--json")
        assert status == 0, err
        i = pmm.inspect(f)
        assert i.data == json.loads(out)
        assert i.format == fmt


@pytest.mark.parametrize("maneuver", ["spiral", "pullout"])
def test_a_spiral_and_a_pull_out_are_the_cli_s(cli, tmp_path, maneuver):
    model = "fixtures/kvlcc2/mmg-published.coefficients.json"
    status, out, err = cli("simulate", model, "--maneuver", maneuver, "--out", tmp_path / "cli")
    assert status == 0, err
    with pytest.warns(pmm.SimulationWarning) as caught:
        sim = pmm.simulate(model, maneuver=maneuver, out=tmp_path / "py")
    file = json.loads((tmp_path / "cli/metrics.json").read_text())
    # The package's file names the options as its keywords, as its metrics do.
    assert json.loads((tmp_path / "py/metrics.json").read_text()) == sim.metrics
    # The same numbers; the warnings name the option each front end's way.
    warnings = sim.metrics.pop("warnings")
    assert [w.replace("hold=", "--hold ") for w in warnings] == file.pop("warnings")
    assert [str(w.message) for w in caught if w.message.kind == "unsettled"] == warnings
    assert sim.metrics == file
    csv = pl.read_csv(tmp_path / "cli/trajectory.csv")
    for c in csv.columns:
        assert sim.trajectory[c].to_list() == csv[c].to_list()
    assert (tmp_path / "cli" / ("spiral.svg" if maneuver == "spiral" else "pull-out.svg")).exists()
    if maneuver == "spiral":
        # The published set is course-unstable: a loop of about half a degree.
        assert sim.metrics["unstable"] and 0.2 < sim.metrics["loop_width_deg"] < 1.0
        assert len(sim.metrics["reverse"]) > 100
    else:
        assert not sim.metrics["stable"] and sim.metrics["residual_gap_deg_s"] > 0.1


def test_a_short_turn_and_a_rudder_in_radians_warn_as_measures():
    import warnings as w
    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        pmm.simulate(["fixtures/mariner/mariner.coefficients.json"], rudder=0.61, duration=200)
    kinds = {x.message.kind for x in caught if isinstance(x.message, pmm.SimulationWarning)}
    assert kinds == {"measures"}
    assert any("below 1°" in str(x.message) for x in caught)


def test_a_plan_is_the_cli_s(cli, tmp_path):
    args = ("fixtures/plan/osv-tunnel.plan.json", "--campaigns", "4", "--band-samples", "20",
            "--check", "fixtures/osv-tunnel/campaign.json")
    status, _, err = cli("plan", *args, "--out", tmp_path / "cli")
    assert status == 0, err
    p = pmm.plan("fixtures/plan/osv-tunnel.plan.json", campaigns=4, band_samples=20,
                 check="fixtures/osv-tunnel/campaign.json", out=tmp_path / "py")
    for name in ("campaign.json", "runs.csv", "plan.json", "plan.md", "check.json", "add.csv",
                 "prior-model.coefficients.json", "motions/openfoam/yaw-1-U0.52.dat",
                 "motions/cfx/sway-yaw-2-U0.4.ccl", "plan-envelope.svg", "plan-se.svg"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert p.runs.height == 24 and p.quality.height == 156
    assert set(p.bands["measure"]) == {"advance_m", "tactical_diameter_m", "turning_diameter_m"}
    assert len(p.check["add"]) == 20
    assert p.campaign["model"]["lpp"] == 4.96 and p.optimised is None and p.statics.height == 0


def test_an_mmg_plan_lists_its_static_tests_and_what_the_table_holds():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pmm.PmmWarning)
        p = pmm.plan("fixtures/plan/kvlcc2-mmg.plan.json", campaigns=0)
    assert p.statics.height == 60 and p.statics["held"].sum() == 35
    assert set(p.runs["test"]) == {"sway", "yaw", "sway-yaw"}
    assert p.campaign["static_table"]["file"].endswith("hmri-static-captive.csv")
