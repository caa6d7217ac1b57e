"""Bad input raises PmmError carrying the Rust error's fields; physics warnings go
through Python's warnings module."""

import json
import warnings

import pytest

import pmm


def edit_run(campaign_dir, run_id, change):
    p = campaign_dir / "campaign.json"
    m = json.loads(p.read_text())
    change(next(r for r in m["runs"] if r["id"] == run_id))
    p.write_text(json.dumps(m))


def test_a_bad_cell_names_file_row_column_value_unit_and_fix(bare_copy):
    f = bare_copy / "bare-sway-U2.csv"
    lines = f.read_text().splitlines()
    t = lines[5].split(",")[0]
    lines[5] = f"{t},-1,abc,3"
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(pmm.PmmError) as e:
        pmm.identify(bare_copy / "campaign.json")
    err = e.value
    assert err.kind == "identify"
    assert err.file.endswith("bare-sway-U2.csv")
    assert err.run == "bare-sway-U2"
    assert err.row == 6  # 1-based, the header is line 1
    assert err.column == "Y"
    assert err.value == "abc"
    assert err.unit == "N"
    assert err.fix == "repair or remove that row"
    assert "abc" in str(err) and "Some(" not in str(err)


def test_every_bad_run_is_reported_together_and_partial_keeps_the_good_ones(bare_copy):
    for name in ("bare-sway-U2.csv", "bare-yaw-U2.csv"):
        f = bare_copy / name
        lines = f.read_text().splitlines()
        lines[3] = lines[3].split(",")[0] + ",x,1,2"
        f.write_text("\n".join(lines) + "\n")
    with pytest.raises(pmm.PmmError) as e:
        pmm.identify(bare_copy / "campaign.json")
    runs = {x["run"] for x in e.value.errors}
    assert {"bare-sway-U2", "bare-yaw-U2"} <= runs
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ident = pmm.identify(bare_copy / "campaign.json", partial=True)
    assert {x["run"] for x in ident.errors} >= {"bare-sway-U2", "bare-yaw-U2"}
    assert "bare-surge-U2" in ident.fits


def test_a_manifest_field_is_named(bare_copy):
    edit_run(bare_copy, "bare-sway-U2", lambda r: r.update(omega=-1.0))
    with pytest.raises(pmm.PmmError) as e:
        pmm.identify(bare_copy / "campaign.json")
    assert e.value.kind == "ingest"
    assert e.value.file.endswith("campaign.json")
    assert e.value.run == "bare-sway-U2"
    assert e.value.column == "omega"
    assert e.value.fix


def test_missing_and_invalid_coefficient_files(tmp_path):
    with pytest.raises(pmm.PmmError) as e:
        pmm.read_coefficients(tmp_path / "none.json")
    assert e.value.kind == "coefficients" and e.value.file.endswith("none.json")
    bad = json.loads(open("fixtures/mariner/mariner.coefficients.json").read())
    bad["format"] = "other/9"
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    with pytest.raises(pmm.PmmError) as e:
        pmm.simulate(tmp_path / "bad.json")
    assert e.value.fix == 'write "format": "pmm-coefficients/1"'


@pytest.mark.parametrize(
    "options, words",
    [
        (dict(maneuver="circle"), "turning, zigzag, schedule, crab, spiral or pullout"),
        (dict(maneuver="spiral", rudder_step=0), "rudder_step=5"),
        (dict(maneuver="pullout", hold=-1), "hold=-1: give a positive time"),
        (dict(rudder="hard"), "give a number"),
        (dict(rudderangle=10), "unknown option `rudderangle`"),
        (dict(thruster={"nosuch": "off"}), "azimuth thruster"),
        (dict(step=-1), "step"),
        (dict(maneuver="schedule"), "maneuver=schedule needs commands=FILE.csv"),
        (dict(mass=-1), "mass=-1: give a positive number"),
        (dict(ship="nosuch.json"), "ship='nosuch.json': cannot read"),
        (dict(tunnel=["bow"]), "tunnel='bow': write NAME=SETTING"),
        (dict(corrector=False), "corrector=False, crossflow and thruster act on"),
        (dict(tunnel=["bow=2"]), "SETTING from -1 to 1"),
    ],
)
def test_bad_simulator_options_are_errors(options, words):
    with pytest.raises(pmm.PmmError) as e:
        pmm.simulate("fixtures/mariner/mariner.coefficients.json", duration=10, **options)
    assert words in str(e.value)
    assert "--" not in str(e.value), "a keyword option's message names a CLI flag"


@pytest.mark.parametrize("key", pmm._pmm.SIMULATOR_OPTIONS)
def test_every_simulator_keyword_is_parsed(key):
    # A value of no type the parser takes: the error must be that value's, naming the
    # keyword; "unknown option" would mean the keyword is in the table of options
    # (pmm::simulate::setup::OPTIONS) and the parser has no arm for it.
    with pytest.raises(pmm.PmmError) as e:
        pmm.simulate("fixtures/mariner/mariner.coefficients.json", **{"duration": 10, key: object()})
    assert "unknown option" not in str(e.value)
    assert f"{key}=<object object" in str(e.value), str(e.value)
    assert "give" in str(e.value) or "write" in str(e.value), str(e.value)


def test_sensitivity_of_a_loopless_spiral_and_reduce_without_a_structure_are_errors():
    m = "fixtures/mariner/mariner.coefficients.json"
    with pytest.raises(pmm.PmmError, match="pull-out's half time"):
        pmm.sensitivity(m, maneuver="spiral")
    with pytest.raises(pmm.PmmError, match="preset"):
        pmm.reduce(m)
    with pytest.raises(pmm.PmmError, match="preset `nope`"):
        pmm.reduce(m, preset="nope")


def test_identification_warnings_are_python_warnings(bare_copy):
    edit_run(bare_copy, "bare-sway-U2", lambda r: r["amplitude"].update(v=-0.7))
    with pytest.warns(pmm.IdentifyWarning) as record:
        ident = pmm.identify(bare_copy / "campaign.json")
    kinds = {w.message.kind for w in record}
    assert {"inconsistent", "sign"} <= kinds
    assert any(isinstance(w.message, pmm.SignWarning) and w.message.run == "bare-sway-U2" for w in record)
    assert {w.kind for w in ident.warnings} == kinds


def test_the_clean_fixture_warns_of_nothing():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ident = pmm.identify("fixtures/osv-bare/campaign.json")
    assert ident.warnings == []


def test_a_diverged_run_warns_and_is_not_valid(tmp_path):
    pmm.identify("fixtures/osv-bare/campaign.json").write(tmp_path)
    with pytest.warns(pmm.SimulationWarning, match="diverged"):
        sim = pmm.simulate([tmp_path / "bare.coefficients.json", "fixtures/osv-sim/thrusters.coefficients.json"],
                           rudder=35, trim=False, duration=300)
    assert not sim.valid
    assert sim.metrics["valid"] is False
    assert sim.trajectory.height > 2  # what was simulated is returned


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(method="bootstrap"), "needs campaign="),
        (dict(campaign="fixtures/osv-tunnel/campaign.json"), "for method=\"bootstrap\""),
        (dict(method="bootstrap", campaign="fixtures/osv-tunnel/campaign.json", assume_se=0.1), "resamples the records"),
        (dict(method="bootstrap", campaign="fixtures/osv-tunnel/campaign.json", block=0), "block=0"),
        (dict(method="jackknife"), "covariance"),
        (dict(method="bootstrap", campaign="fixtures/osv-both/campaign.json"), "say which the model is"),
        (dict(assume_se=-1), "assume_se=-1: give a positive fraction"),
        (dict(method="bootstrap", campaign="fixtures/osv-both/campaign.json", config="nosuch"),
         "config='nosuch' is not in the campaign"),
        (dict(samples=0), "samples=0: give the number of derivative sets"),
    ],
)
def test_bad_uncertainty_options_are_errors(kwargs, words):
    with pytest.raises(pmm.PmmError) as e:
        pmm.uncertainty("fixtures/mariner/mariner.coefficients.json" if "campaign" not in kwargs else (),
                        **{"samples": 4, "duration": 10, **kwargs})
    assert words in str(e.value)
    assert "--" not in str(e.value), "a keyword option's message names a CLI flag"


def test_a_bad_compare_threshold_is_named_as_a_keyword():
    m = "fixtures/mariner/mariner.coefficients.json"
    with pytest.raises(pmm.PmmError) as e:
        pmm.compare(m, m, threshold=-1)
    assert "threshold=-1: give a fraction of the channel amplitude" in str(e.value)


@pytest.mark.parametrize(
    "options",
    [dict(rudder=float("nan")), dict(duration=float("inf")), dict(step=0), dict(heading=float("nan"), maneuver="zigzag"),
     dict(max_rudder=float("nan")), dict(rudder_rate=0), dict(mass=-1.0), dict(step=1e-9, duration=1e6)],
)
def test_numbers_out_of_range_are_errors_for_people(options):
    with pytest.raises(pmm.PmmError) as e:
        pmm.simulate("fixtures/mariner/mariner.coefficients.json", **{"duration": 20, **options})
    text = str(e.value)
    assert "NaN" not in text and "inf " not in text and "not a number°" not in text and "not a number °" not in text


def test_every_identification_warning_kind_has_its_class():
    kinds = set(pmm._pmm.WARNING_KINDS)
    assert kinds == set(pmm._WARNING_CLASSES)
    for kind in kinds:
        cls = pmm._WARNING_CLASSES[kind]
        assert issubclass(cls, pmm.IdentifyWarning) and cls.__name__ in pmm.__all__


def test_an_unknown_run_s_fit_is_an_identify_error():
    ident = pmm.identify("fixtures/osv-bare/campaign.json")
    with pytest.raises(pmm.PmmError) as e:
        ident._inner.fit("nosuch")
    assert e.value.kind == "identify" and "bare-sway-U2" in str(e.value)
    with pytest.raises(KeyError):
        ident.fits["nosuch"]


def test_a_run_outside_the_tested_motion_warns_and_stays_valid():
    ident = pmm.identify("fixtures/osv-tunnel/realistic/campaign.json")
    with pytest.warns(pmm.SimulationWarning) as record:
        sim = pmm.simulate([ident.models["tunnel"], "fixtures/osv-sim/thrusters.coefficients.json"],
                           rudder=20, trim=False, duration=300)
    assert sim.valid
    kinds = [w.message.kind for w in record]
    assert kinds.count("envelope") == len(sim.metrics["envelope"]) >= 1
    assert any("Δu′ = (u − U0)/U" in str(w.message) for w in record)


def test_options_in_messages_fixes_and_warnings_are_keywords():
    # The library names options neutrally; the package spells them as keywords in the
    # message, the fix and the warnings, and never leaves a reference unspelled.
    with pytest.raises(pmm.PmmError) as e:
        pmm.uncertainty("fixtures/mariner/mariner.coefficients.json", samples=4, duration=10)
    for text in (str(e.value), e.value.fix):
        assert "assume_se=0.05" in text, text
        assert "⟨" not in text and "--" not in text, text
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pmm.uncertainty("fixtures/mariner/mariner.coefficients.json", samples=4, duration=10,
                        assume_se=0.01, keep_outside=True, ranking=False)
    for w in caught:
        assert "⟨" not in str(w.message) and "--" not in str(w.message), str(w.message)
