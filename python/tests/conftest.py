"""Shared fixtures of the pmm Python tests: the repository root (the tests run on the
fixtures the Rust tests use) and the CLI binary the bit-identity tests compare with."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    """Every test runs from the repository root, where the fixtures' paths start."""
    monkeypatch.chdir(ROOT)


@pytest.fixture(scope="session")
def cli():
    """Runs the `pmm` binary ($PMM_BIN, else target/debug/pmm or target/release/pmm,
    which `cargo test` / `cargo build` leave); returns (status, stdout, stderr)."""
    candidates = [os.environ.get("PMM_BIN"), ROOT / "target/debug/pmm", ROOT / "target/release/pmm",
                  shutil.which("pmm")]
    binary = next((str(c) for c in candidates if c and pathlib.Path(c).exists()), None)
    if binary is None:
        pytest.fail("no pmm binary: run `cargo build` (or set PMM_BIN)")

    def run(*args):
        r = subprocess.run([binary, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
        return r.returncode, r.stdout, r.stderr

    return run


@pytest.fixture()
def bare_copy(tmp_path):
    """A copy of the noise-free bare-hull campaign to break."""
    dst = tmp_path / "osv-bare"
    shutil.copytree(ROOT / "fixtures/osv-bare", dst, ignore=shutil.ignore_patterns("realistic"))
    return dst
