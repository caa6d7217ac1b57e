"""Any keyword arguments, of any type, give a result or a PmmError / TypeError: never a
panic of the Rust side (pyo3's PanicException), a hang or a NaN in the results."""

import math
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pmm

KEYS = ["maneuver", "rudder", "heading", "side", "step", "output_step", "duration", "integrator", "rtol",
        "atol", "trim", "max_rudder",
        "rudder_rate", "rudder_lag", "corrector", "crossflow", "thruster", "tunnel", "mass", "izz", "xg", "nosuch"]
VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["turning", "zigzag", "schedule", "port", "starboard", "adaptive", "rk4", "euler", "", "x"]),
    st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
    st.lists(st.sampled_from(["bow=1", "bow=0@10", "port=off", "starboard=fixed:30", "x=y", "=", "bow=nan"]), max_size=3),
    st.dictionaries(st.sampled_from(["port", "starboard", "x"]), st.sampled_from(["off", "steered", "fixed:10", "fixed:nan", "?"]), max_size=2),
)
OUTCOMES = {"simulated": 0, "refused": 0}
MODELS = [["fixtures/mariner/mariner.coefficients.json"],
          ["fixtures/osv-sim/hull.coefficients.json", "fixtures/osv-sim/thrusters.coefficients.json"]]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(st.sampled_from(MODELS), st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=5))
def test_simulate_takes_any_options_without_panicking(models, options):
    # A short run: the point is the argument handling, not the maneuver.
    options = {**options, "duration": min(abs(options.get("duration") or 20), 60)
               if isinstance(options.get("duration"), (int, float)) and not isinstance(options.get("duration"), bool)
               else options.get("duration", 20)}
    for key in ("step", "output_step"):
        if isinstance(options.get(key), (int, float)) and not isinstance(options.get(key), bool):
            step = options[key]
            if math.isfinite(step) and 0 < step < 0.01:
                options[key] = 0.01
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            sim = pmm.simulate(models, **options)
            OUTCOMES["simulated"] += 1
        except (pmm.PmmError, TypeError, OverflowError):
            OUTCOMES["refused"] += 1
            return
    for c in sim.trajectory.columns:
        assert sim.trajectory[c].is_finite().all(), c
    assert "NaN" not in str(sim.metrics)


def test_the_options_above_reached_the_simulator_too():
    """Run after the test above (file order): the strategies are not all refusals."""
    if OUTCOMES["simulated"] + OUTCOMES["refused"] == 0:
        pytest.skip("run with the test above")
    print(OUTCOMES)
    assert OUTCOMES["simulated"] >= 20, OUTCOMES
