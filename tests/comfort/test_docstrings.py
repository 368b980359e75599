"""Every public function and class of railride.comfort (weighting.py aside: its own pass)
documents itself in numpydoc sections, as the API pages show them; every function that
evaluates a quantity of a standard or of Sperling names its source in a References section.
(The Examples run as doctests in tests/test_docstring_examples.py.)"""

import importlib
import inspect
import pkgutil

import pytest

import railride.comfort

HELPERS = {  # checks and containers with no standard behind them: no References asked
    "railride.comfort.en12299_index.flags",
    "railride.comfort.spectrum.checked_band",
    "railride.comfort.spectrum.band_mask",
}


def public_items():
    for info in pkgutil.iter_modules(railride.comfort.__path__):
        if info.name.startswith("weighting"):
            continue
        name = f"railride.comfort.{info.name}"
        module = importlib.import_module(name)
        for attr, item in vars(module).items():
            defined_here = getattr(item, "__module__", "") == name
            if not attr.startswith("_") and defined_here:
                if inspect.isfunction(item) or inspect.isclass(item):
                    yield f"{name}.{attr}", item


def sections(item) -> set[str]:
    lines = (inspect.getdoc(item) or "").splitlines()
    pairs = zip(lines, lines[1:], strict=False)  # each line with the one below it
    return {a for a, b in pairs if b and set(b) == {"-"} and len(b) == len(a)}


ITEMS = dict(public_items())


def test_the_modules_are_all_seen():
    modules = {name.rsplit(".", 1)[0] for name in ITEMS}
    assert {"railride.comfort.en12299", "railride.comfort.sperling"} <= modules
    assert len(modules) >= 11


@pytest.mark.parametrize("name", sorted(ITEMS))
def test_public_item_has_numpydoc_sections(name):
    item, found = ITEMS[name], sections(ITEMS[name])
    if inspect.isclass(item):
        assert found & {"Attributes", "Parameters"}, (name, found)
        return
    assert "Parameters" in found and found & {"Returns", "Yields"}, (name, found)
    assert "Examples" in found, (name, found)
    if name not in HELPERS:
        assert "References" in found, (name, found)
