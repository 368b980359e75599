"""Study files (TOML): a base scenario and what varies across its cases.

Keys that vary are dotted paths into the scenario (``speeds``, ``irregularities.0.seed``,
``control.actuators.force_limit``, ``tilt.strategy``), into the vehicle's parameters
(``vehicle.secondary.vertical_damping``, SI), or ``controller`` (a controller of the base
scenario's ``[control]`` by name, or ``"passive"``). Values are in the scenario's units.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from railride.files import Strict, read_toml, validate

# Parameters each distribution takes: (required, optional)
DISTRIBUTIONS: dict[str, tuple[set[str], set[str]]] = {
    "uniform": ({"low", "high"}, set()),
    "normal": ({"mean", "std"}, set()),
    "lognormal": ({"median", "sigma"}, set()),
    "integers": ({"low", "high"}, set()),
    "choice": ({"values"}, set()),
}


class Distribution(Strict):
    """One random draw per sample, in the unit of the key it sets.

    Attributes
    ----------
    distribution : {"uniform", "normal", "lognormal", "integers", "choice"}
        Uniform [low, high), normal (mean, std), lognormal (median, sigma of the
        logarithm), integers [low, high] inclusive, or one of ``values``.
    low, high : float, optional
        Bounds of "uniform" and "integers" (whole numbers for "integers"), low < high.
    mean, std : float, optional
        Of "normal", std > 0.
    median, sigma : float, optional
        Of "lognormal": the median (> 0) and the standard deviation of the logarithm (> 0).
    values : list, optional
        The choices of "choice", non-empty.

    Raises
    ------
    pydantic.ValidationError
        Parameters that do not belong to the distribution, or out of range (named by
        `railride.files.validate` as an InputError for a file).

    Examples
    --------
    >>> Distribution(distribution="uniform", low=20.0, high=40.0).high
    40.0
    """

    distribution: Literal["uniform", "normal", "lognormal", "integers", "choice"]
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None
    median: float | None = None
    sigma: float | None = None
    values: list[Any] | None = None

    @model_validator(mode="after")
    def _parameters(self):
        required, optional = DISTRIBUTIONS[self.distribution]
        given = {
            k
            for k in ("low", "high", "mean", "std", "median", "sigma", "values")
            if getattr(self, k) is not None
        }
        if given - required - optional or required - given:
            raise ValueError(
                f"{self.distribution} takes {', '.join(sorted(required))}; "
                f"got {', '.join(sorted(given)) or 'none'}"
            )
        if self.distribution in ("uniform", "integers") and not self.low < self.high:
            raise ValueError(f"needs low < high, got low = {self.low:g}, high = {self.high:g}")
        if self.distribution == "integers" and not (
            self.low.is_integer() and self.high.is_integer()
        ):
            raise ValueError("integers needs whole numbers for low and high")
        if self.distribution == "normal" and not self.std > 0:
            raise ValueError(f"needs std > 0, got {self.std:g}")
        if self.distribution == "lognormal" and not (self.median > 0 and self.sigma > 0):
            raise ValueError(f"needs median > 0 and sigma > 0, got {self.median:g}, {self.sigma:g}")
        if self.distribution == "choice" and not self.values:
            raise ValueError("choice needs a non-empty list of values")
        return self


class RandomSpec(Strict):
    """Monte Carlo draws from the study seed.

    Attributes
    ----------
    samples : int
        Number of samples (cases), ≥ 1.
    draws : dict of str to Distribution
        Per dotted key, its distribution; every key is drawn for every sample.
    """

    samples: int = Field(ge=1)
    draws: dict[str, Distribution] = Field(min_length=1)


class Variant(Strict):
    """A named set of values applied together (not crossed with each other).

    Attributes
    ----------
    name : str
        The variant's name, a column of the results.
    set : dict of str to any
        Per dotted key, its value (in the scenario's units).
    """

    name: str = Field(min_length=1)
    set: dict[str, Any] = Field(min_length=1)


class Study(Strict):
    """A study file as read (module docstring).

    Attributes
    ----------
    name : str
        The study's name.
    title : str, default ""
        One line for reports.
    scenario : str
        The base scenario file, relative to the study file.
    seed : int, default 0
        Seed of the random draws.
    set : dict of str to any
        Values for every case, by dotted key.
    variants : list of Variant
        One of them per case (names unique).
    grid : dict of str to list
        Crossed: every combination is a case.
    random : RandomSpec, optional
        Monte Carlo draws.
    metrics : dict of str to str
        Column name → path in the run summary (`railride.studies.metrics`).
    task_cases : int, optional
        Cases per Dask task; automatic if omitted.
    """

    name: str = Field(min_length=1)
    title: str = ""
    scenario: str  # the base scenario file, relative to the study file
    seed: int = 0  # study seed of the random draws
    set: dict[str, Any] = {}  # values for every case
    variants: list[Variant] = []  # one of them per case
    grid: dict[
        str, Annotated[list[Any], Field(min_length=1)]
    ] = {}  # crossed: every combination is a case
    random: RandomSpec | None = None
    metrics: dict[str, str] = Field(min_length=1)  # column name -> path in the run summary
    task_cases: int | None = Field(default=None, ge=1)  # cases per Dask task; default: automatic

    @model_validator(mode="after")
    def _unique_variants(self):
        names = [v.name for v in self.variants]
        twice = next((n for n in names if names.count(n) > 1), None)
        if twice:
            raise ValueError(f"variant name {twice!r} given twice")
        return self


def load_study(path: Path) -> Study:
    """Read and validate a study file.

    Parameters
    ----------
    path : Path
        The study file (TOML).

    Returns
    -------
    Study
        As read.

    Raises
    ------
    InputError
        An unreadable file or a key missing, unknown or out of range, naming the file and
        the key.
    """
    return validate(Study, read_toml(path), str(path))
