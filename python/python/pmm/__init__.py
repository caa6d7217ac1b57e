"""pmm for Python: hydrodynamic derivatives from captive PMM tests, on the pmm Rust library.

Every number comes from the Rust function the ``pmm`` command line calls; this package
only turns the results into polars DataFrames and Python objects. Conventions are the
library's: body axes (x forward, y starboard, z down), SI units and radians, the prime
system of the reference speed, Fourier series ``A0 + Σ Ak cos kωt + Bk sin kωt``.

>>> import pmm
>>> ident = pmm.identify("fixtures/osv-bare/campaign.json")
>>> ident.coefficients.filter(name="Yv")["nd"].round(6).to_list()
[-0.015784]

Errors are :class:`PmmError` (with ``file``, ``row``, ``column``, ``value``, ``unit``,
``fix``); physics warnings go through Python's :mod:`warnings` as :class:`PmmWarning`
subclasses.
"""

from __future__ import annotations

import io
import json
import os
import warnings as _warnings
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import polars as pl

from . import _pmm
from ._pmm import PmmError, TRAJECTORY_COLUMNS

__version__: str = _pmm.__version__

__all__ = [
    "Plan",
    "plan",
    "PmmError",
    "PmmWarning",
    "IdentifyWarning",
    "UnconvergedWarning",
    "TooFewPeriodsWarning",
    "OmegaPrimeWarning",
    "ResidualWarning",
    "IllConditionedWarning",
    "IncompleteWarning",
    "RecordWarning",
    "InconsistentWarning",
    "SignWarning",
    "ConstantChannelWarning",
    "MotionWarning",
    "SimulationWarning",
    "UncertaintyWarning",
    "FreeRunningWarning",
    "Validation",
    "FreeRunningUpdate",
    "validate",
    "verify",
    "Verification",
    "update_free",
    "Coefficients",
    "Identification",
    "Simulation",
    "Comparison",
    "Ranking",
    "Reduction",
    "Uncertainty",
    "Inspection",
    "inspect",
    "identify",
    "read_coefficients",
    "simulate",
    "compare",
    "sensitivity",
    "reduce",
    "uncertainty",
    "TRAJECTORY_COLUMNS",
]

PathLike = Union[str, "os.PathLike[str]"]


# ------------------------------------------------------------------ warnings


class PmmWarning(UserWarning):
    """A physics or data warning of pmm: ``kind`` (as in diagnostics.json), ``run`` (or
    None) and ``message`` (what it means and what to do)."""

    def __init__(self, message: str, kind: str = "", run: Optional[str] = None):
        super().__init__(message)
        self.message = message
        self.kind = kind
        self.run = run

    def __repr__(self) -> str:
        return f"{type(self).__name__}(kind={self.kind!r}, run={self.run!r}, message={self.message!r})"


class IdentifyWarning(PmmWarning):
    """A warning of the identification (too few periods, unconverged periods, ω′ outside
    the ITTC range 0.25–4, an ill-conditioned system, a large residual, ...)."""


class SimulationWarning(PmmWarning):
    """A simulated run that diverged or left the tested motion: its measures are not
    valid (``Simulation.valid`` is False) or are extrapolated. ``kind`` is
    ``diverged``, ``envelope``, ``low-speed`` (the low-speed hull, with its assumed
    drag, carried part of the run), ``unsettled`` (a spiral step or a pull-out that did
    not settle) or ``measures`` (a measure the run cannot give, such as a tactical
    diameter of a turn too short, or a rudder angle below 1° that looks like radians)."""


class FreeRunningWarning(PmmWarning):
    """A free-running study's warning: an approach speed off the model's U0, a model
    not valid on a record, a parameter moved beyond 3 prior σ, an ill-conditioned
    update."""


class UncertaintyWarning(PmmWarning):
    """A maneuver-uncertainty study's warning (excluded samples, a nominal run outside
    the tested motion)."""


class UnconvergedWarning(IdentifyWarning):
    """`unconverged`: a harmonic changes between the last two periods (Fig. 6.4)."""


class TooFewPeriodsWarning(IdentifyWarning):
    """`too-few-periods`: fewer than two whole periods: convergence cannot be checked."""


class OmegaPrimeWarning(IdentifyWarning):
    """`omega-prime`: ω′ outside the ITTC range 0.25–4 (memory effects)."""


class ResidualWarning(IdentifyWarning):
    """`residual`: the Fourier fit leaves a large residual."""


class IllConditionedWarning(IdentifyWarning):
    """`ill-conditioned`: the sway-yaw system is ill-conditioned."""


class IncompleteWarning(IdentifyWarning):
    """`incomplete`: some derivatives cannot be identified from the runs given."""


class RecordWarning(IdentifyWarning):
    """`record`: something noticed while reading a record (a restart)."""


class InconsistentWarning(IdentifyWarning):
    """`inconsistent`: a run contradicts its group's model."""


class SignWarning(IdentifyWarning):
    """`sign`: a damping derivative of the wrong sign, or runs disagreeing in sign."""


class ConstantChannelWarning(IdentifyWarning):
    """`constant-channel`: a channel holds no measured force."""


class MotionWarning(IdentifyWarning):
    """`motion`: the motion a tank run's channels measured differs from the manifest's
    (ω, amplitude, phase), or is not harmonic."""


_WARNING_CLASSES: Dict[str, type] = {
    "unconverged": UnconvergedWarning,
    "too-few-periods": TooFewPeriodsWarning,
    "omega-prime": OmegaPrimeWarning,
    "residual": ResidualWarning,
    "ill-conditioned": IllConditionedWarning,
    "incomplete": IncompleteWarning,
    "record": RecordWarning,
    "inconsistent": InconsistentWarning,
    "sign": SignWarning,
    "constant-channel": ConstantChannelWarning,
    "motion": MotionWarning,
}


def _identify_warning_class(kind: str) -> type:
    """The :class:`IdentifyWarning` subclass of a kind (``omega-prime`` →
    :class:`OmegaPrimeWarning`), so that ``warnings.simplefilter`` can pick one."""
    return _WARNING_CLASSES.get(kind, IdentifyWarning)


def _warn(w: PmmWarning) -> None:
    _warnings.warn(w, stacklevel=3)


# ------------------------------------------------------------------ coefficient files


class Coefficients:
    """A coefficient file (spec §3): read from disk, identified, reduced or an increment.

    ``data`` is the file as a dict; ``derivatives`` a DataFrame (name, nd, si, se,
    from, method); ``covariance`` the joint covariance of ``nd`` (or None).

    >>> hull = pmm.read_coefficients("fixtures/osv-sim/hull.coefficients.json")
    >>> hull.derivatives.columns
    ['name', 'nd', 'si', 'se', 'from', 'method']
    """

    def __init__(self, text: str, path: Optional[PathLike] = None, label: Optional[str] = None):
        self._text = text
        self.data: Dict[str, Any] = json.loads(text)
        self.path: Optional[Path] = Path(path) if path is not None else None
        self._label = label or (str(path) if path is not None else self.data.get("name", "coefficients"))

    @property
    def name(self) -> str:
        """The set's human-readable name."""
        return self.data.get("name", "")

    @property
    def reference_speed(self) -> float:
        """U0 [m/s] of the prime system."""
        return self.data["reference_speed"]

    @property
    def derivatives(self) -> pl.DataFrame:
        """One row per derivative: name, nd (prime), si, se (of nd), from (runs), method."""
        rows = self.data.get("derivatives", {})
        return pl.DataFrame(
            {
                "name": list(rows),
                "nd": [d["nd"] for d in rows.values()],
                "si": [d.get("si") for d in rows.values()],
                "se": [d.get("se") for d in rows.values()],
                "from": [d.get("from") for d in rows.values()],
                "method": [d.get("method") for d in rows.values()],
            },
            schema={"name": pl.String, "nd": pl.Float64, "si": pl.Float64, "se": pl.Float64,
                    "from": pl.String, "method": pl.String},
        )

    @property
    def covariance(self) -> Optional[pl.DataFrame]:
        """The covariance of the nd values: a column ``name`` and one column per
        derivative (None when the file carries none)."""
        c = self.data.get("covariance")
        if not c:
            return None
        names = c["names"]
        frame = {"name": names}
        for j, n in enumerate(names):
            frame[n] = [row[j] for row in c["matrix"]]
        return pl.DataFrame(frame)

    def write(self, path: PathLike) -> Path:
        """Writes the file (validated) to ``path``, as pmm writes coefficient files."""
        _pmm.write_coefficients(self._arg(), os.fspath(path))
        return Path(path)

    def _arg(self) -> Union[str, Tuple[str, str]]:
        """What the extension module takes: the path, or (name, JSON text)."""
        if self.path is not None:
            return os.fspath(self.path)
        return (self._label, self._text)

    def __repr__(self) -> str:
        where = f", path={str(self.path)!r}" if self.path else ""
        return f"Coefficients(name={self.name!r}, derivatives={len(self.data.get('derivatives', {}))}{where})"


ModelLike = Union[PathLike, Coefficients]


def _model_args(models: Union[ModelLike, Sequence[ModelLike]]) -> List[Union[str, Tuple[str, str]]]:
    if isinstance(models, (str, os.PathLike, Coefficients)):
        models = [models]
    out: List[Union[str, Tuple[str, str]]] = []
    for m in models:
        out.append(m._arg() if isinstance(m, Coefficients) else os.fspath(m))
    return out


def read_coefficients(path: PathLike) -> Coefficients:
    """Reads and validates a coefficient file (as every pmm command does).

    >>> mariner = pmm.read_coefficients("fixtures/mariner/mariner.coefficients.json")
    >>> mariner.reference_speed
    7.7175
    """
    return Coefficients(_pmm.read_coefficients(os.fspath(path)), path=path)


# ------------------------------------------------------------------ records


class Inspection:
    """What pmm reads from a record file (``pmm inspect``): ``data`` (the dict of
    ``pmm inspect --json``: format, files read, time column, samples, span, step,
    ``periods`` of the ω given) and ``columns`` (name, unit from the header, min, max)."""

    def __init__(self, text: str):
        self.data: Dict[str, Any] = json.loads(text)
        cols = self.data.get("columns", [])
        self.columns: pl.DataFrame = pl.DataFrame(
            {
                "name": [c["name"] for c in cols],
                "unit": [c.get("unit") for c in cols],
                "min": [c.get("min") for c in cols],
                "max": [c.get("max") for c in cols],
            },
            schema={"name": pl.String, "unit": pl.String, "min": pl.Float64, "max": pl.Float64},
        )

    @property
    def format(self) -> str:
        """The format detected (csv, parquet, openfoam, starccm, cfx, ...)."""
        return self.data["format"]

    @property
    def periods(self) -> Optional[float]:
        """Whole periods of the ω given that the record holds (None without ω)."""
        return self.data.get("periods")

    def __repr__(self) -> str:
        return (f"Inspection(format={self.format!r}, samples={self.data.get('samples')}, "
                f"columns={self.columns['name'].to_list()})")


def inspect(file: PathLike, omega: Optional[float] = None, time: Optional[str] = None,
            mat_columns: Optional[Dict[str, Sequence[str]]] = None) -> Inspection:
    """What pmm reads from a record file before you write the manifest
    (``pmm inspect``): format, columns with the units a CFD header states, sampling,
    and with ``omega`` [rad/s] how many periods of the run it holds. ``mat_columns``
    names a MAT file's matrix columns as a run's ``mat_columns`` does
    (``{"raw": ["t", "ch1", ...]}``).

    >>> i = pmm.inspect("fixtures/osv-bare/bare-sway-U2.csv", omega=0.053763)
    >>> i.format, i.periods >= 1
    ('csv', True)
    """
    matrices = None if mat_columns is None else [(k, list(v)) for k, v in mat_columns.items()]
    return Inspection(_pmm.inspect(os.fspath(file), omega=omega, time=time, mat_columns=matrices))


# ------------------------------------------------------------------ identification


class Identification:
    """An identified campaign (``pmm identify``).

    - ``coefficients``: every configuration's derivatives, one DataFrame (config, name,
      nd, si, se, from, method);
    - ``models``: the coefficient file of each configuration (:class:`Coefficients`);
    - ``covariance``: each configuration's covariance of nd (DataFrames);
    - ``warnings``: the warnings (also issued through :mod:`warnings`);
    - ``fits``: per run, the analysed window: t, and record, regression, model for X, Y, N;
    - ``write(dir)``: the files ``pmm identify --out dir`` writes.
    """

    def __init__(self, inner: Any, campaign: PathLike):
        self._inner = inner
        self.campaign = Path(campaign)
        self.models: Dict[str, Coefficients] = {
            config: Coefficients(text, label=f"{campaign} ({config})")
            for config, text in inner.coefficient_files()
        }
        self.warnings: List[PmmWarning] = [
            _identify_warning_class(w["kind"])(w["message"], kind=w["kind"], run=w.get("run"))
            for w in json.loads(inner.warnings())
        ]
        self.errors: List[Dict[str, Any]] = list(inner.errors())
        self._fits: Optional[Dict[str, pl.DataFrame]] = None

    @property
    def configs(self) -> List[str]:
        """The campaign's configurations, in order of appearance."""
        return list(self._inner.configs())

    @property
    def coefficients(self) -> pl.DataFrame:
        """Every configuration's derivatives: config, name, nd, si, se, from, method."""
        frames = [m.derivatives.select(pl.lit(c).alias("config"), pl.all()) for c, m in self.models.items()]
        return pl.concat(frames) if frames else pl.DataFrame()

    @property
    def covariance(self) -> Dict[str, Optional[pl.DataFrame]]:
        """Per configuration, the covariance of the nd values (see :attr:`Coefficients.covariance`)."""
        return {c: m.covariance for c, m in self.models.items()}

    @property
    def runs(self) -> pl.DataFrame:
        """The fitted runs: id, config, test, speed_m_s."""
        rows = self._inner.runs()
        return pl.DataFrame(
            {"id": [r[0] for r in rows], "config": [r[1] for r in rows], "test": [r[2] for r in rows],
             "speed_m_s": [r[3] for r in rows]},
            schema={"id": pl.String, "config": pl.String, "test": pl.String, "speed_m_s": pl.Float64},
        )

    @property
    def fits(self) -> Dict[str, pl.DataFrame]:
        """Per run id, the analysed window (SI): t, X_record, X_regression, X_model, and
        the same for Y and N: the record, its Fourier regression and the identified
        model along the run's motion (Fig. 6.17)."""
        if self._fits is None:
            self._fits = {rid: pl.DataFrame(self._inner.fit(rid)) for rid in self.runs["id"]}
        return self._fits

    def diagnostics(self, config: str) -> Dict[str, Any]:
        """A configuration's ``<config>.diagnostics.json`` as a dict."""
        return json.loads(self._inner.diagnostics(config))

    def write(self, dir: PathLike, force: bool = False) -> List[Path]:
        """Writes ``<config>.coefficients.json`` and ``<config>.diagnostics.json`` into
        ``dir``, byte for byte what ``pmm identify --out dir`` writes, published whole
        with its ``outputs.json`` (see :func:`verify`). A ``dir`` holding files pmm did
        not write is refused unless ``force=True``, which replaces it."""
        return [Path(p) for p in self._inner.write(os.fspath(dir), force=force)]

    def __repr__(self) -> str:
        return f"Identification(campaign={str(self.campaign)!r}, configs={self.configs}, warnings={len(self.warnings)})"


def identify(campaign: PathLike, order: int = 3, periods: Optional[int] = None, partial: bool = False) -> Identification:
    """Identifies a campaign (``pmm identify``): reads the manifest and the records, fits
    Fourier series of ``order`` over the last ``periods`` whole periods (default: each
    run's), and solves for the derivatives of every configuration.

    Bad runs raise :class:`PmmError` listing every problem (``errors``); with
    ``partial=True`` what the good runs determine is returned and ``errors`` lists the
    rest. Warnings are issued as :class:`IdentifyWarning` subclasses.

    >>> ident = pmm.identify("fixtures/osv-bare/campaign.json")
    >>> ident.configs
    ['bare']
    >>> sorted(ident.fits)[:2]
    ['bare-surge-U2', 'bare-sway-U2']
    """
    inner = _pmm.identify(os.fspath(campaign), order=order, periods=periods, partial=partial)
    ident = Identification(inner, campaign)
    for w in ident.warnings:
        _warn(w)
    return ident


# ------------------------------------------------------------------ simulation


class Simulation:
    """A simulated maneuver (``pmm simulate``): ``trajectory`` (DataFrame of
    :data:`TRAJECTORY_COLUMNS`: t, x0, y0, psi, u, v, r, delta, beta, U; SI, radians),
    ``metrics`` (the dict of metrics.json), ``lines`` (the measures for people),
    ``valid`` (False when the run diverged: its measures are not to be used) and
    ``tunnel_settings`` (DataFrame: t and each tunnel thruster's setting at each state;
    only t without one)."""

    def __init__(self, result: Dict[str, Any]):
        self.trajectory: pl.DataFrame = pl.DataFrame(result["trajectory"], schema={c: pl.Float64 for c in TRAJECTORY_COLUMNS})
        devices = result.get("tunnel_settings", {})
        self.tunnel_settings: pl.DataFrame = pl.DataFrame(
            {"t": self.trajectory["t"], **{name: pl.Series(name, v, dtype=pl.Float64) for name, v in devices.items()}}
        )
        self.metrics: Dict[str, Any] = json.loads(result["metrics"])
        self.lines: List[str] = list(result["lines"])
        self.valid: bool = bool(result["valid"])

    def __repr__(self) -> str:
        return f"Simulation({self.metrics.get('description', '')!r}, steps={self.trajectory.height}, valid={self.valid})"


def simulate(models: Union[ModelLike, Sequence[ModelLike]], out: Optional[PathLike] = None, force: bool = False,
             **options: Any) -> Simulation:
    """Simulates a maneuver of the model that the coefficient files add up to
    (``pmm simulate``).

    ``options`` are ``pmm simulate``'s flags by name: ``maneuver`` ("turning",
    "zigzag", "schedule", "crab": from rest sideways to ``side``, the azimuth
    thrusters abeam and the heading held by the tunnel thruster; it needs a file with
    ``low_speed``; "spiral": Dieudonné's steps of δ and the reverse spiral's steady
    turns, the loop's ``loop_width_deg`` and ``loop_height_deg_s``; "pullout": the
    residual r after a turn each way), ``rudder`` [deg] (35; the spiral's largest step
    25, the pull-out's turn 20), ``rudder_step`` [deg] (the spiral's, 5), ``hold`` [s]
    (each spiral step and pull-out phase, 25 L/U0), ``heading`` [deg], ``heading_period`` [s] (the
    crab's heading loop, 60), ``side`` ("port", "starboard"), ``commands`` (schedule
    CSV), ``step`` [s] (RK4's or Euler's step; the adaptive integrator's output step),
    ``output_step`` [s] (the adaptive integrator's, default ``step``), ``duration`` [s],
    ``integrator`` ("adaptive", the default: Dormand–Prince 5(4) with error control and
    events; "rk4", "euler": fixed steps), ``rtol``, ``atol`` (the adaptive integrator's
    tolerances, 1e-6; ``atol`` is dimensionless, × L, U0, U0/L), ``trim`` (False: start at u = U0 without the
    straight-course equilibrium), ``initial`` ((u, v, r): start from this state, m/s,
    m/s, deg/s), ``max_rudder``, ``rudder_rate``, ``rudder_lag``,
    ``corrector``, ``crossflow`` (C1, C2), ``thruster`` ({name: "off" | "steered" |
    "fixed:DEG"}), ``tunnel`` (["bow=1@120", ...]), ``ship`` (JSON file), ``mass``,
    ``izz``, ``xg``. With ``out``, trajectory.csv and metrics.json are written there.

    A run that diverged is returned with ``valid`` False and a :class:`SimulationWarning`.

    >>> sim = pmm.simulate("fixtures/mariner/mariner.coefficients.json", rudder=20, duration=300)
    >>> sim.trajectory.columns[:4]
    ['t', 'x0', 'y0', 'psi']
    >>> round(sim.metrics["tactical_diameter_m"])
    1160
    """
    r = Simulation(_pmm.simulate(_model_args(models), None if out is None else os.fspath(out), force=force,
                                 **options))
    if not r.valid:
        _warn(SimulationWarning("the run diverged; its measures are not valid: " + "; ".join(r.lines[:2]), kind="diverged"))
    for e in r.metrics.get("envelope", []):
        _warn(SimulationWarning(f"outside the tested motion: {e['message']}", kind="envelope"))
    # The measures' warnings: a spiral's step or a pull-out's release that did not
    # settle, or a measure a turn cannot give (too short, a rudder angle in radians).
    settling = options.get("maneuver") in ("spiral", "pullout")
    for w in r.metrics.get("warnings", []):
        _warn(SimulationWarning(w, kind="unsettled" if settling else "measures"))
    if "low_speed" in r.metrics:
        _warn(SimulationWarning(r.metrics["low_speed"]["message"], kind="low-speed"))
    return r


# ------------------------------------------------------------------ comparison, ranking, reduction


class Comparison:
    """Two coefficient sets compared (``pmm compare``): ``table`` (one row per
    derivative: its values in A and B and the force change it makes), ``increment``
    (the set B − A, with its covariance) and ``significant`` (the names whose change
    exceeds the threshold)."""

    def __init__(self, comparison: str, increment: str):
        self.data: Dict[str, Any] = json.loads(comparison)
        self.table: pl.DataFrame = pl.DataFrame(self.data["rows"], infer_schema_length=None)
        self.threshold: float = self.data["threshold"]
        self.increment = Coefficients(increment, label="increment B − A")

    @property
    def significant(self) -> List[str]:
        """The derivatives whose change is significant."""
        if "significant" not in self.table.columns:
            return []
        return self.table.filter(pl.col("significant"))["name"].to_list()

    def __repr__(self) -> str:
        return f"Comparison(rows={self.table.height}, significant={len(self.significant)})"


def compare(a: ModelLike, b: ModelLike, threshold: float = 0.05, out: Optional[PathLike] = None,
            force: bool = False) -> Comparison:
    """Compares set B with set A (``pmm compare A B``), e.g. the hull with and without
    the working bow tunnel thruster. With ``out``, comparison.csv and
    increment.coefficients.json are written there.

    >>> both = pmm.identify("fixtures/osv-both/campaign.json")
    >>> c = pmm.compare(both.models["bare"], both.models["tunnel"])
    >>> c.significant[:2]
    ['N0', 'Y0']
    """
    (x,) = _model_args(a)
    (y,) = _model_args(b)
    return Comparison(*_pmm.compare(x, y, threshold=threshold, out=None if out is None else os.fspath(out),
                                   force=force))


class Ranking:
    """A sensitivity ranking (``pmm sensitivity``): ``table`` (one row per perturbed
    derivative: its error [%]), ``significant``, and the whole ranking in ``data``.
    Mucha's ranking of a turn holds the turning-circle parameters; a ranking by one
    measure (a spiral, a pull-out, or ``measure=``) names it in ``measure`` and holds
    each row's ``value`` and ``change``."""

    def __init__(self, text: str):
        self.data: Dict[str, Any] = json.loads(text)
        #: The measure ranked by (None: Mucha's turning parameters).
        self.measure: Optional[str] = self.data.get("measure")
        rows = []
        for r in self.data["rows"]:
            d = r.get("deviation") or {}
            rows.append({
                "name": r["name"],
                "perturbation": r["perturbation"],
                "error_percent": d.get("error") if self.measure is None else r.get("error_percent"),
                "significant": r["significant"],
                "failure": r.get("failure"),
            })
        self.table: pl.DataFrame = pl.DataFrame(rows, schema={"name": pl.String, "perturbation": pl.Float64,
                                                              "error_percent": pl.Float64, "significant": pl.Boolean,
                                                              "failure": pl.String})

    @property
    def significant(self) -> List[str]:
        """The significant derivatives, largest error first."""
        return self.table.filter(pl.col("significant")).sort("error_percent", descending=True)["name"].to_list()

    def __repr__(self) -> str:
        return f"Ranking(rows={self.table.height}, significant={self.significant})"


def sensitivity(models: Union[ModelLike, Sequence[ModelLike]], terms: Iterable[str] = (), perturbation: float = 0.1,
                both_signs: bool = False, weights: Tuple[float, float, float] = (0.4, 0.4, 0.2),
                threshold: float = 5.0, threads: int = 0, measure: Optional[str] = None,
                **options: Any) -> Ranking:
    """Ranks derivatives by Mucha's method (``pmm sensitivity``): each one perturbed by
    ``perturbation``, the turning circle simulated again, advance, tactical and turning
    diameter weighed by ``weights``; significant above ``threshold`` %. ``terms``
    selects derivatives or groups (``"Y-r"``); ``options`` are :func:`simulate`'s.
    Any other maneuver (``maneuver="spiral"``, ``"pullout"``) is ranked by the relative
    change of its own measure (the loop width; the residual gap, or a stable ship's half
    time), or of ``measure`` (a key of its metrics) when given.

    >>> rk = pmm.sensitivity("fixtures/mariner/mariner.coefficients.json", terms=["Yv", "Nr"], duration=600)
    >>> sorted(rk.table["name"].to_list())
    ['Nr', 'Yv']
    >>> pmm.sensitivity("fixtures/mariner/mariner.coefficients.json", terms=["Nv"], maneuver="pullout").measure
    'first.half_time_s'
    """
    return Ranking(_pmm.sensitivity(_model_args(models), terms=list(terms), perturbation=perturbation,
                                    both_signs=both_signs, weights=tuple(weights), threshold=threshold,
                                    threads=threads, measure=measure, **options))


class Reduction:
    """A reduced coefficient set (``pmm reduce``): ``model`` (the reduced
    :class:`Coefficients`), ``kept``, ``dropped``, ``absent`` and ``notes``."""

    def __init__(self, reduction: str, file: str):
        self.data: Dict[str, Any] = json.loads(reduction)
        self.model = Coefficients(file, label="reduced")
        self.kept: List[str] = list(self.data.get("kept", []))
        self.dropped: List[str] = [d["name"] for d in self.data.get("dropped", [])]
        self.absent: List[str] = list(self.data.get("absent", []))
        self.notes: List[str] = list(self.data.get("notes", []))

    def __repr__(self) -> str:
        return f"Reduction(kept={len(self.kept)}, dropped={len(self.dropped)})"


def reduce(models: Union[ModelLike, Sequence[ModelLike]], preset: Optional[str] = None,
           ranking: Optional[PathLike] = None, keep: Iterable[str] = ()) -> Reduction:
    """Reduces the model (``pmm reduce``) to a thesis preset (``"bare-hull"``,
    Eq. 6.9–6.11; ``"bow-thruster"``, Eq. 6.12–6.14; ``"integrated"``, Eq. 6.22–6.24)
    or to what a ranking (``sensitivity.csv``) found significant; ``keep`` names
    derivatives kept whatever.

    >>> r = pmm.reduce(["fixtures/osv-sim/hull.coefficients.json", "fixtures/osv-sim/azimuth.coefficients.json"],
    ...                preset="bow-thruster")
    >>> len(r.kept), "Y0" in r.kept
    (31, True)
    """
    return Reduction(*_pmm.reduce(_model_args(models), preset=preset,
                                  ranking=None if ranking is None else os.fspath(ranking), keep=list(keep)))


class Uncertainty:
    """A maneuver-uncertainty study (``pmm uncertainty``): ``summary`` (the dict of
    uncertainty.json: nominal measures, statistics and bands), ``samples`` (one row per
    drawn set: its status and measures), ``variance`` (which derivative's uncertainty
    matters, per measure) and ``warnings``."""

    def __init__(self, summary: str, samples: str, variance: str):
        self.summary: Dict[str, Any] = json.loads(summary)
        self.samples: pl.DataFrame = pl.read_csv(io.StringIO(samples), infer_schema_length=None)
        self.variance: pl.DataFrame = (pl.read_csv(io.StringIO(variance), infer_schema_length=None)
                                       if variance.strip() else pl.DataFrame())
        self.warnings: List[str] = list(self.summary.get("warnings", []))

    @property
    def stats(self) -> pl.DataFrame:
        """Per measure: nominal, mean, sd and the 2.5 / 97.5 % quantiles."""
        rows = []
        for key, s in self.summary.get("measures", {}).items():
            rows.append({"measure": key, **{k: v for k, v in s.items() if isinstance(v, (int, float))}})
        return pl.DataFrame(rows)

    def __repr__(self) -> str:
        return f"Uncertainty(samples={self.samples.height})"


def uncertainty(models: Union[ModelLike, Sequence[ModelLike]] = (), samples: int = 1000, seed: int = 1,
                threads: int = 0, assume_se: Optional[float] = None, nearest_psd: bool = False,
                keep_outside: bool = False, ranking: bool = True, method: str = "covariance",
                campaign: Optional[PathLike] = None, config: Optional[str] = None, block: int = 1,
                **options: Any) -> Uncertainty:
    """Propagates the derivatives' uncertainty to a maneuver (``pmm uncertainty``):
    ``samples`` sets drawn from the multivariate normal of the files' joint covariance
    (``assume_se``: a relative standard error for derivatives without one;
    ``nearest_psd``: the nearest positive semi-definite covariance), or with
    ``method="bootstrap"`` identified again from ``campaign``'s resampled residuals
    (``config``, ``block``; ``models`` are then added to the identified set). Each set
    is simulated with :func:`simulate`'s ``options``; ``seed`` gives the same results
    for any thread count; ``ranking`` adds the first-order variance split.

    >>> u = pmm.uncertainty("fixtures/mariner/mariner.coefficients.json", samples=20, assume_se=0.05, duration=300, ranking=False)
    >>> u.samples.height
    20
    """
    u = Uncertainty(*_pmm.uncertainty(_model_args(models) if models else [], samples=samples, seed=seed,
                                      threads=threads, assume_se=assume_se, nearest_psd=nearest_psd,
                                      keep_outside=keep_outside, ranking=ranking, method=method,
                                      campaign=None if campaign is None else os.fspath(campaign),
                                      config=config, block=block, **options))
    for w in u.warnings:
        _warn(UncertaintyWarning(w, kind="uncertainty"))
    return u


# ------------------------------------------------------------------ free-running records


class Validation:
    """Models scored on free-running records (``pmm validate``).

    - ``summary``: one row per record and model: the measured and predicted overshoots
      (and their times) or turning measures, the RMS heading and yaw-rate errors, the
      end position error in ship lengths, and whether the run is valid;
    - ``data``: ``summary.json`` as a dict;
    - ``warnings``: the warnings (also issued as :class:`FreeRunningWarning`).
    """

    def __init__(self, text: str, csv: str, warnings: List[str]):
        self.data: Dict[str, Any] = json.loads(text)
        self.summary: pl.DataFrame = pl.read_csv(io.StringIO(csv))
        self.warnings: List[str] = list(warnings)
        for w in self.warnings:
            _warn(FreeRunningWarning(w))

    def __repr__(self) -> str:
        return f"Validation(records={len(self.data['records'])}, models={self.data['models']})"


def validate(models: Union[ModelLike, Sequence[ModelLike]], free: PathLike, out: Optional[PathLike] = None,
             force: bool = False, **options: Any) -> Validation:
    """Scores models (one coefficient file each) on the free-running records of the
    manifest ``free`` (``pmm validate``): each record simulated on its own rudder
    history from its approach; with ``out``, the files and figures of
    ``pmm validate --out``. Simulator keywords as for :func:`simulate`.

    >>> v = pmm.validate("fixtures/kvlcc2/mmg.coefficients.json", "fixtures/kvlcc2/free-running.json")
    >>> v.summary.height
    9
    """
    text, csv, warnings = _pmm.validate(_model_args(models), os.fspath(free),
                                        out=None if out is None else os.fspath(out), force=force, **options)
    return Validation(text, csv, warnings)


class Plan:
    """A campaign designed before it runs (``pmm plan``).

    - ``data``: ``plan.json`` as a dict: what each maneuver reaches (``reach``), the
      envelope (``target``), the runs, the cost, the predicted quality and bands;
    - ``runs``: the planned runs (the layout ``pmm synth --plan`` reads) as a DataFrame;
    - ``campaign``: the manifest of the planned runs as a dict;
    - ``quality``: per derivative the prior's value, the predicted se and the spread
      over the virtual campaigns (a DataFrame; empty without a Monte Carlo);
    - ``bands``: per maneuver and measure the nominal value and the 95 % band;
    - ``optimised``: with a ``run_budget`` in the plan, the naive grid against the
      chosen design (their shapes, predicted se, Monte Carlo RMS error and 95 % range),
      as a dict, else None;
    - ``statics``: for an MMG prior, the static tests (kind, beta_deg, delta_deg,
      speed_ms, held: whether the static campaign holds it), a DataFrame (empty
      otherwise);
    - ``check``: with ``check=``, which maneuvers the campaign covers and the runs it
      lacks, as a dict; ``markdown``: ``plan.md``; ``warnings``: the compromises.
    """

    def __init__(self, text: str, markdown: str, runs: str, campaign: str, check: Optional[str],
                 warnings: List[str]):
        self.data: Dict[str, Any] = json.loads(text)
        self.markdown = markdown
        self.runs: pl.DataFrame = pl.read_csv(io.StringIO(runs))
        self.campaign: Dict[str, Any] = json.loads(campaign)
        q = (self.data.get("quality") or {}).get("derivatives", [])
        self.quality: pl.DataFrame = pl.DataFrame(
            {
                "term": [d["term"] for d in q],
                "prior": [float(d["prior"]) for d in q],
                "se": [float(d["se"]) for d in q],
                "spread": [float(d["spread"]) for d in q],
            },
            schema={"term": pl.Utf8, "prior": pl.Float64, "se": pl.Float64, "spread": pl.Float64},
        )
        rows = [(b["maneuver"], m["measure"], m["nominal"], m["band"][0], m["band"][1])
                for b in self.data.get("bands", []) for m in b["measures"]]
        self.bands: pl.DataFrame = pl.DataFrame(
            {
                "maneuver": [r[0] for r in rows],
                "measure": [r[1] for r in rows],
                "nominal": [float(r[2]) for r in rows],
                "p2_5": [float(r[3]) for r in rows],
                "p97_5": [float(r[4]) for r in rows],
            },
            schema={"maneuver": pl.Utf8, "measure": pl.Utf8, "nominal": pl.Float64,
                    "p2_5": pl.Float64, "p97_5": pl.Float64},
        )
        self.optimised: Optional[Dict[str, Any]] = self.data.get("optimised")
        tests = (self.data.get("statics") or {}).get("tests", [])
        self.statics: pl.DataFrame = pl.DataFrame(
            {
                "id": [t["id"] for t in tests],
                "kind": [t["kind"] for t in tests],
                "beta_deg": [float(t["beta_deg"]) for t in tests],
                "delta_deg": [float(t["delta_deg"]) for t in tests],
                "speed_ms": [float(t["speed_ms"]) for t in tests],
                "held": [bool(t["held"]) for t in tests],
            },
            schema={"id": pl.Utf8, "kind": pl.Utf8, "beta_deg": pl.Float64, "delta_deg": pl.Float64,
                    "speed_ms": pl.Float64, "held": pl.Boolean},
        )
        self.check: Optional[Dict[str, Any]] = None if check is None else json.loads(check)
        self.warnings: List[str] = list(warnings)
        for w in self.warnings:
            _warn(PmmWarning(w))

    def __repr__(self) -> str:
        return f"Plan(runs={self.runs.height}, maneuvers={len(self.data['reach'])})"


def plan(plan_file: PathLike, out: Optional[PathLike] = None, force: bool = False, campaigns: int = 20,
         band_samples: int = 200, seed: int = 1, threads: int = 0, check: Optional[PathLike] = None) -> Plan:
    """Designs a campaign before it runs (``pmm plan``): the runs that cover what the
    prior reaches in each maneuver, the predicted se of each derivative from
    ``campaigns`` virtual campaigns, and each measure's 95 % band; ``check=`` compares
    an existing campaign with it; with ``out``, every file of ``pmm plan --out``.

    >>> p = pmm.plan("fixtures/plan/osv-tunnel.plan.json", campaigns=0)
    >>> p.runs.height
    24
    """
    r = _pmm.plan(os.fspath(plan_file), out=None if out is None else os.fspath(out), force=force,
                  campaigns=campaigns, band_samples=band_samples, seed=seed, threads=threads,
                  check=None if check is None else os.fspath(check))
    return Plan(*r)


class FreeRunningUpdate:
    """A model updated from free-running records, the manifest's ``prior`` weighing it
    (``pmm identify`` on a manifest with ``free_running``).

    - ``model``: the updated coefficient file (:class:`Coefficients`; ``method``
      ``free-running``, each parameter's ``prior``);
    - ``parameters``: name, estimated, prior, prior_se, posterior, posterior_se,
      shift_prior_sigma, posterior_over_prior_se;
    - ``left_out``: each record predicted by the model updated without it;
    - ``smoothed``: per record the smoothed states, rates and their sd (a DataFrame);
    - ``diagnostics``: the diagnostics file as a dict; ``lines``: the printed table.
    """

    def __init__(self, model: str, diagnostics: str, smoothed: List[Tuple[str, str]], lines: List[str],
                 warnings: List[str]):
        self.model = Coefficients(model, label="free-running update")
        self.diagnostics: Dict[str, Any] = json.loads(diagnostics)
        rows = self.diagnostics["parameters"]
        self.parameters: pl.DataFrame = pl.DataFrame(
            {
                "name": [r["name"] for r in rows],
                "estimated": [r["estimated"] for r in rows],
                "prior": [r["prior"] for r in rows],
                "prior_se": [r["prior_se"] for r in rows],
                "posterior": [r["posterior"] for r in rows],
                "posterior_se": [r["posterior_se"] for r in rows],
                "shift_prior_sigma": [r.get("shift_prior_sigma") for r in rows],
                "posterior_over_prior_se": [r.get("posterior_over_prior_se") for r in rows],
            },
            schema={"name": pl.String, "estimated": pl.Boolean, "prior": pl.Float64, "prior_se": pl.Float64,
                    "posterior": pl.Float64, "posterior_se": pl.Float64, "shift_prior_sigma": pl.Float64,
                    "posterior_over_prior_se": pl.Float64},
        )
        loo = self.diagnostics.get("leave_one_out", [])
        self.left_out: pl.DataFrame = pl.DataFrame(
            {
                "record": [r["record"] for r in loo],
                "prior_rms_psi_deg": [r["prior_rms_psi_deg"] for r in loo],
                "updated_rms_psi_deg": [r["updated_rms_psi_deg"] for r in loo],
            },
            schema={"record": pl.String, "prior_rms_psi_deg": pl.Float64, "updated_rms_psi_deg": pl.Float64},
        )
        self.smoothed: Dict[str, pl.DataFrame] = {k: pl.read_csv(io.StringIO(v)) for k, v in smoothed}
        self.lines: List[str] = list(lines)
        self.warnings: List[str] = list(warnings)
        for w in self.warnings:
            _warn(FreeRunningWarning(w))

    def __repr__(self) -> str:
        n = int(self.parameters["estimated"].sum())
        return f"FreeRunningUpdate(estimated={n}, records={len(self.smoothed)})"


def update_free(manifest: PathLike) -> FreeRunningUpdate:
    """Updates the manifest's ``prior`` from its free-running records (an EKF and RTS
    smoother per record, inverse dynamics, a maximum a posteriori fit).

    >>> up = pmm.update_free("fixtures/kvlcc2/free-running.json")
    >>> int(up.parameters["estimated"].sum())
    8
    """
    return FreeRunningUpdate(*_pmm.update_free(os.fspath(manifest)))


# ------------------------------------------------------------------ output folders


class Verification:
    """An output folder checked against its ``outputs.json`` (:func:`verify`)."""

    def __init__(self, record: str, differences: List[str], inputs_changed: List[str]) -> None:
        #: ``outputs.json``: the command, pmm's version and commit, the inputs and outputs
        #: with their SHA-256 and size, start and end (UTC).
        self.record: Dict[str, Any] = json.loads(record)
        #: Each file that is missing, changed or not written by that command.
        self.differences: List[str] = differences
        #: Inputs that changed or are gone since (for information).
        self.inputs_changed: List[str] = inputs_changed

    @property
    def ok(self) -> bool:
        """True when the folder is exactly as published."""
        return not self.differences

    def __repr__(self) -> str:
        return f"Verification(ok={self.ok}, outputs={len(self.record['outputs'])}, differences={len(self.differences)})"


def verify(dir: PathLike) -> Verification:
    """Checks a folder a pmm command or function wrote against its ``outputs.json``
    (``pmm verify DIR``): every listed file present with its size and SHA-256, no
    other file.

    >>> import pathlib, tempfile
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "compare"
    >>> c = pmm.compare("fixtures/osv-tunnel/truth.coefficients.json", "fixtures/osv-bare/truth.coefficients.json", out=out)
    >>> pmm.verify(out).ok
    True
    """
    return Verification(*_pmm.verify(os.fspath(dir)))
