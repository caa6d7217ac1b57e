"""The examples in the package's docstrings run (from the repository root)."""

import doctest
import warnings

import pmm


def test_docstring_examples():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = doctest.testmod(pmm, extraglobs={"pmm": pmm}, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 15
    assert result.failed == 0


def test_every_public_function_has_an_example():
    for name in pmm.__all__:
        obj = getattr(pmm, name)
        if callable(obj) and not isinstance(obj, type):
            assert ">>>" in (obj.__doc__ or ""), f"pmm.{name} has no example"
