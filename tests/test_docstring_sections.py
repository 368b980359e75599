"""The API pages (docs/api/*.md, mkdocstrings) show every public function and class of the
documented packages with numpydoc sections: each parameter of the signature under Parameters
(or, for a data class, its fields under Attributes) and a Returns section where the function
returns a value. numpydoc's own parser and validator (numpydoc.validate) read the docstrings.

Public methods are read the same way. The modules in TO_DO are those still without these
sections (METHODS_TO_DO: in their methods): a module leaves the list once its docstrings are
complete (a test says when), and a module not on it fails the test when one of its functions,
classes or methods loses a section."""

import enum
import functools
import importlib
import inspect
import pkgutil
from pathlib import Path

import pytest
from numpydoc.docscrape import get_doc_object
from numpydoc.validate import Validator

DOCS_API = Path(__file__).resolve().parents[1] / "docs" / "api"
PACKAGES = sorted(p.stem for p in DOCS_API.glob("*.md"))  # one API page per package or module

TO_DO: list[str] = []  # modules whose public functions and classes still lack these sections
METHODS_TO_DO: list[str] = []  # and those whose public methods do


def modules(package: str) -> list[str]:
    root = importlib.import_module(f"railride.{package}")
    if not hasattr(root, "__path__"):
        return [root.__name__]
    return [root.__name__] + [  # sub-packages too (railride.multibody.vehicle, ...)
        info.name for info in pkgutil.walk_packages(root.__path__, f"{root.__name__}.")
    ]


def public_items(module_name: str) -> list[tuple[str, object]]:
    """The functions and classes defined in the module under public names, as the API page
    lists them (mkdocs.yml filters out the names that start with an underscore); a compiled
    (numba) function by its Python function."""
    module = importlib.import_module(module_name)
    found = []
    for attr, item in vars(module).items():
        item = getattr(item, "py_func", item)
        if (
            not attr.startswith("_")
            and getattr(item, "__module__", "") == module_name
            and (inspect.isfunction(item) or inspect.isclass(item))
        ):
            found.append((f"{module_name}.{attr}", item))
    return found


def missing_sections(item: object) -> list[str]:
    """What the docstring of ``item`` lacks: "docstring", "Parameters: a, b", "Returns"."""
    check = Validator(get_doc_object(item))
    if not check.raw_doc.strip():
        return ["docstring"]
    if getattr(item, "_is_protocol", False):  # typing.Protocol: an interface, never called
        return []
    if inspect.isclass(item) and issubclass(item, enum.Enum):  # members, not a constructor
        return []
    documented = {name.lstrip("*") for name in check.doc_all_parameters}
    if inspect.isclass(item):
        documented |= {
            n.strip() for names, _, _ in check.doc["Attributes"] for n in names.split(",")
        }
    lacking = [p for p in check.signature_parameters if p.lstrip("*") not in documented]
    found = [f"Parameters: {', '.join(lacking)}"] if lacking else []
    if check.is_function_or_method and check.method_returns_something and not check.returns:
        found.append("Returns")
    return found


def public_methods(module_name: str) -> list[tuple[str, object]]:
    """The public methods (static and class methods too) that the module's public classes
    define themselves; an interface's (typing.Protocol) and an Enum's aside."""
    found = []
    for class_name, cls in public_items(module_name):
        if not inspect.isclass(cls) or getattr(cls, "_is_protocol", False):
            continue
        if issubclass(cls, enum.Enum):
            continue
        for attr, member in vars(cls).items():
            function = getattr(member, "__func__", member)
            if not attr.startswith("_") and inspect.isfunction(function):
                found.append((f"{class_name}.{attr}", function))
    return found


FINDERS = {"functions and classes": public_items, "methods": public_methods}


@functools.cache
def report(package: str, kind: str) -> dict[str, dict[str, list[str]]]:
    """Per module of ``package``, its public items of ``kind`` (`FINDERS`) that lack a
    section, and what they lack."""
    found: dict[str, dict[str, list[str]]] = {}
    for module_name in modules(package):
        for name, item in FINDERS[kind](module_name):
            if lacks := missing_sections(item):
                found.setdefault(module_name, {})[name] = lacks
    return found


def still_to_do(kind: str) -> list[str]:
    return TO_DO if kind == "functions and classes" else TO_DO + METHODS_TO_DO


@pytest.mark.parametrize("kind", FINDERS)
@pytest.mark.parametrize("package", PACKAGES)
def test_public_api_has_parameters_and_returns_sections(package, kind):
    lacking = {
        name: lacks
        for module_name, items in report(package, kind).items()
        if module_name not in still_to_do(kind)
        for name, lacks in items.items()
    }
    assert lacking == {}, "\n".join(f"{name}: {'; '.join(v)}" for name, v in lacking.items())


@pytest.mark.parametrize("kind", FINDERS)
def test_to_do_lists_only_modules_still_to_do(kind):
    listed = TO_DO if kind == "functions and classes" else METHODS_TO_DO
    lacking = {module for package in PACKAGES for module in report(package, kind)}
    done = sorted(set(listed) - lacking)
    assert done == [], f"complete now: take them off the list: {done}"


def test_the_checker_sees_what_is_missing():
    def bare(speed, length):
        """No sections."""
        return speed * length

    def documented(speed, length):
        """Time to pass.

        Parameters
        ----------
        speed : float
            Speed (m/s).
        length : float
            Length (m).

        Returns
        -------
        float
            Time (s).
        """
        return length / speed

    def procedure():
        """Returns nothing, takes nothing: no section needed."""

    assert missing_sections(bare) == ["Parameters: speed, length", "Returns"]
    assert missing_sections(documented) == []
    assert missing_sections(procedure) == []
    assert missing_sections(lambda: 1) == ["docstring"]
