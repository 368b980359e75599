"""The Examples sections of the docstrings run as doctests, so the reference documentation
(mkdocs.yml, the API pages) shows code that works and numbers that are true."""

import doctest
import importlib
import pkgutil

import pytest

PACKAGES = (
    "model",
    "engine",
    "comfort",
    "track",
    "control",
    "contact",
    "realtime",
    "motion",
    "scenario",
    "studies",
    "files",
    "vehicles",
    "fmu",
    "analysis",
    "cli",
    "gui",
)


def module_names(package: str) -> list[str]:
    root = importlib.import_module(f"railride.{package}")
    if not hasattr(root, "__path__"):  # a module (railride.files)
        return [root.__name__]
    return [root.__name__] + [
        f"{root.__name__}.{info.name}" for info in pkgutil.iter_modules(root.__path__)
    ]


MODULES = [name for package in PACKAGES for name in module_names(package)]


def examples(name: str) -> list[doctest.DocTest]:
    module = importlib.import_module(name)
    return [t for t in doctest.DocTestFinder().find(module, name) if t.examples]


@pytest.mark.parametrize("name", MODULES)
def test_examples_run_as_written(name):
    report: list[str] = []
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in examples(name):
        runner.run(test, out=report.append)
    assert runner.failures == 0, "".join(report)


@pytest.mark.parametrize("package", PACKAGES)
def test_every_package_has_examples(package):
    assert sum(len(examples(name)) for name in module_names(package)) > 0, package
