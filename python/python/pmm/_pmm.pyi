"""Type stubs of the extension module ``pmm._pmm`` (Rust, PyO3). Use the functions of
``pmm`` instead: they return polars DataFrames and typed objects built on these."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

ModelArg = Union[str, Tuple[str, str]]
"""A coefficient file's path, or ``(name, JSON text)`` of a file in memory."""

__version__: str
TRAJECTORY_COLUMNS: List[str]
WARNING_KINDS: List[str]
SIMULATOR_OPTIONS: List[str]

class PmmError(ValueError):
    """An error of pmm, with the fields of the Rust error (None where it has none)."""

    kind: str
    file: Optional[str]
    run: Optional[str]
    row: Optional[int]
    column: Optional[str]
    value: Optional[str]
    unit: Optional[str]
    fix: Optional[str]
    errors: List[Dict[str, Any]]

class Identification:
    def coefficient_files(self) -> List[Tuple[str, str]]: ...
    def diagnostics(self, config: str) -> str: ...
    def warnings(self) -> str: ...
    def configs(self) -> List[str]: ...
    def runs(self) -> List[Tuple[str, str, str, float]]: ...
    def fit(self, run: str) -> Dict[str, List[float]]: ...
    def errors(self) -> List[Dict[str, Any]]: ...
    def write(self, dir: str, force: bool = False) -> List[str]: ...

def identify(campaign: str, order: int = 3, periods: Optional[int] = None, partial: bool = False) -> Identification: ...
def inspect(file: str, omega: Optional[float] = None, time: Optional[str] = None,
            mat_columns: Optional[List[Tuple[str, List[str]]]] = None) -> str: ...
def read_coefficients(path: str) -> str: ...
def write_coefficients(model: ModelArg, path: str) -> None: ...
def simulate(models: Sequence[ModelArg], out: Optional[str] = None, force: bool = False, **options: Any) -> Dict[str, Any]: ...
def compare(a: ModelArg, b: ModelArg, threshold: float = 0.05, out: Optional[str] = None, force: bool = False) -> Tuple[str, str]: ...
def verify(dir: str) -> Tuple[str, List[str], List[str]]: ...
def plan(
    plan: str,
    out: Optional[str] = None,
    force: bool = False,
    campaigns: int = 20,
    band_samples: int = 200,
    seed: int = 1,
    threads: int = 0,
    check: Optional[str] = None,
) -> Tuple[str, str, str, str, Optional[str], List[str]]: ...
def sensitivity(
    models: Sequence[ModelArg],
    terms: Sequence[str] = ...,
    perturbation: float = 0.1,
    both_signs: bool = False,
    weights: Tuple[float, float, float] = (0.4, 0.4, 0.2),
    threshold: float = 5.0,
    threads: int = 0,
    measure: Optional[str] = None,
    **options: Any,
) -> str: ...
def reduce(
    models: Sequence[ModelArg],
    preset: Optional[str] = None,
    ranking: Optional[str] = None,
    keep: Sequence[str] = ...,
) -> Tuple[str, str]: ...
def uncertainty(
    models: Sequence[ModelArg] = ...,
    samples: int = 1000,
    seed: int = 1,
    threads: int = 0,
    assume_se: Optional[float] = None,
    nearest_psd: bool = False,
    keep_outside: bool = False,
    ranking: bool = True,
    method: str = "covariance",
    campaign: Optional[str] = None,
    config: Optional[str] = None,
    block: int = 1,
    **options: Any,
) -> Tuple[str, str, str]: ...
def validate(
    models: Sequence[ModelArg],
    free: str,
    out: Optional[str] = None,
    force: bool = False,
    **options: Any,
) -> Tuple[str, str, List[str]]: ...
def update_free(
    manifest: str,
) -> Tuple[str, str, List[Tuple[str, str]], List[str], List[str]]: ...
