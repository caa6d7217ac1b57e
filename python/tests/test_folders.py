"""Output folders written by the package are published whole, as the CLI's are."""

import json

import pytest

import pmm


def names(d):
    return sorted(p.name for p in d.iterdir())


def test_a_new_result_replaces_the_old_one_whole_and_verifies(tmp_path):
    out = tmp_path / "out"
    pmm.identify("fixtures/osv-both/campaign.json").write(out)
    assert "tunnel.coefficients.json" in names(out)
    written = pmm.identify("fixtures/osv-bare/campaign.json").write(out)
    assert [p.name for p in written] == ["bare.coefficients.json", "bare.diagnostics.json"]
    assert all(p.parent == out for p in written), written  # the target, not the staging folder
    assert names(out) == ["bare.coefficients.json", "bare.diagnostics.json", "outputs.json"]
    v = pmm.verify(out)
    assert v.ok, v.differences
    assert v.record["command"][0] == "pmm.Identification.write"
    assert any(i["path"].endswith("bare-sway-U2.csv") for i in v.record["inputs"])
    # No staging folder is left beside it.
    assert names(tmp_path) == ["out"]


def test_verify_names_what_changed(tmp_path):
    out = tmp_path / "sim"
    pmm.simulate("fixtures/mariner/mariner.coefficients.json", duration=60, out=out)
    (out / "metrics.json").write_text("{}")
    (out / "mine.txt").write_text("notes")
    v = pmm.verify(out)
    assert not v.ok
    assert any(d.startswith("metrics.json: changed") for d in v.differences), v.differences
    assert any(d.startswith("mine.txt: not written") for d in v.differences), v.differences


def test_a_folder_pmm_did_not_write_is_refused_unless_forced(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes")
    with pytest.raises(pmm.PmmError) as e:
        pmm.compare("fixtures/osv-tunnel/truth.coefficients.json", "fixtures/osv-tunnel/truth.coefficients.json",
                    out=out)
    assert "notes.txt" in str(e.value) and "force=True" in str(e.value), str(e.value)
    assert names(out) == ["notes.txt"]
    pmm.compare("fixtures/osv-tunnel/truth.coefficients.json", "fixtures/osv-tunnel/truth.coefficients.json",
                out=out, force=True)
    assert "notes.txt" not in names(out)
    assert pmm.verify(out).ok


def test_out_naming_a_file_is_refused(tmp_path):
    f = tmp_path / "report.txt"
    f.write_text("x")
    with pytest.raises(pmm.PmmError) as e:
        pmm.simulate("fixtures/mariner/mariner.coefficients.json", duration=60, out=f)
    assert "is a file" in str(e.value)
    assert f.read_text() == "x"


def test_a_failed_call_leaves_the_previous_result(tmp_path):
    out = tmp_path / "sim"
    pmm.simulate("fixtures/mariner/mariner.coefficients.json", duration=60, out=out)
    before = (out / "outputs.json").read_bytes()
    with pytest.raises(pmm.PmmError):
        pmm.simulate("fixtures/mariner/mariner.coefficients.json", duration=-1, out=out)
    assert (out / "outputs.json").read_bytes() == before
    assert pmm.verify(out).ok
    assert names(tmp_path) == ["sim"]
    assert json.loads(before)["pmm"]["version"] == pmm.__version__


def test_inspect_names_a_mat_matrix_s_columns():
    cols = ["t", "ch1", "ch2", "ch3", "sway_mm", "yaw_deg", "carriage_mps"]
    i = pmm.inspect("fixtures/tank-pmm/bare-sway-yaw-2-U2.mat", mat_columns={"raw": cols})
    assert i.data["time_column"] == "t" and i.data["samples"] == 257
    with pytest.raises(pmm.PmmError) as e:
        pmm.inspect("fixtures/tank-pmm/bare-sway-yaw-2-U2.mat")
    assert "mat_columns" in str(e.value)


def test_a_failed_write_names_the_folder_not_its_staging(tmp_path):
    # The fault hook is read once per process: a fresh interpreter.
    import os
    import subprocess
    import sys
    out = tmp_path / "sim"
    code = ("import pmm\n"
            "try:\n"
            f"    pmm.simulate('fixtures/mariner/mariner.coefficients.json', duration=60, out={str(out)!r})\n"
            "except pmm.PmmError as e:\n"
            "    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={**os.environ, "PMM_FAIL_AT_WRITE": "2"})
    assert "injected fault" in r.stdout, r.stdout + r.stderr
    assert str(out) in r.stdout and ".pmm-" not in r.stdout, r.stdout
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []
