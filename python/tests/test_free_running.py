"""Free-running records in the package: pmm.validate and pmm.update_free give the
command line's numbers."""

import json
import warnings

import polars as pl

import pmm

MODELS = ["fixtures/kvlcc2/mmg.coefficients.json", "fixtures/kvlcc2/mmg-published.coefficients.json"]


def test_validate_gives_the_cli_summary(cli, tmp_path):
    status, _, err = cli("validate", *MODELS, "--free", "fixtures/kvlcc2/free-running.json", "--out", tmp_path / "cli")
    assert status == 0, err
    v = pmm.validate(MODELS, "fixtures/kvlcc2/free-running.json", out=tmp_path / "py")
    assert v.summary.height == 18
    assert (tmp_path / "py" / "summary.csv").read_bytes() == (tmp_path / "cli" / "summary.csv").read_bytes()
    cli_json = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert v.data["records"] == cli_json["records"]
    row = v.summary.filter((pl.col("record") == "hsva-zigzag-20-05") & (pl.col("model") == "mmg"))
    assert abs(row["overshoot1_deg_measured"][0] - 8.05) < 0.01


def test_update_free_gives_the_cli_file(cli, tmp_path):
    status, _, err = cli("identify", "fixtures/kvlcc2/free-running.json", "--out", tmp_path)
    assert status == 0, err
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        up = pmm.update_free("fixtures/kvlcc2/free-running.json")
    file = json.loads((tmp_path / "free-running.coefficients.json").read_text())
    assert up.model.data == file
    est = up.parameters.filter(pl.col("estimated"))
    assert "mmg.rudder.neutral_deg" in est["name"].to_list()
    d0 = est.filter(pl.col("name") == "mmg.rudder.neutral_deg")
    assert d0["posterior_se"][0] < d0["prior_se"][0]
    assert set(up.smoothed) == {f"hsva-zigzag-{r}" for r in
                                ["05-01", "10-01", "15-01", "10-05", "15-05", "20-05", "25-05", "30-05", "35-05"]}
    assert up.left_out.height == 9
    assert "udot" in up.smoothed["hsva-zigzag-20-05"].columns


def test_update_free_refuses_a_manifest_without_prior(tmp_path):
    m = json.loads(open("fixtures/kvlcc2/free-running.json").read())
    del m["prior"]
    del m["estimate"]
    del m["prior_se"]
    for r in m["free_running"]:
        r["file"] = str((__import__("pathlib").Path("fixtures/kvlcc2").resolve() / r["file"]))
    p = tmp_path / "free.json"
    p.write_text(json.dumps(m))
    try:
        pmm.update_free(p)
    except pmm.PmmError as e:
        assert "prior" in str(e)
    else:
        raise AssertionError("no error")
