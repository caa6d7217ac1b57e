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


def test_the_stubs_cover_the_extension_module():
    import pathlib
    import re

    stub = (pathlib.Path(pmm.__file__).parent / "_pmm.pyi").read_text()
    declared = set(re.findall(r"^(?:def|class) (\w+)", stub, re.M))
    public = {n for n in dir(pmm._pmm) if not n.startswith("_") and callable(getattr(pmm._pmm, n))}
    assert public <= declared, f"not in _pmm.pyi: {sorted(public - declared)}"
