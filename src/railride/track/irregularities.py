"""Track irregularities: random profiles from spectra, measured profiles, sums of profiles
(the discrete defects `Dip` and `Joint` are in `railride.track.defects`, reached from here
too).

Every class here is a vertical rail profile in the sense of ``railride.track.profile``:
``vertical(s) -> (z_left, z_right)`` (m, z up), ``vertical_slope(s)`` (m/m) and
``shortest_wavelength`` (m). Profiles that also move the rails sideways implement the
lateral analogue, :class:`LateralProfile`: ``lateral(s) -> (y_left, y_right)`` (m, y left)
and ``lateral_slope(s)``. Rails with no lateral data have none of these methods; treat them
as laterally perfect.

Two-rail quantities, fixed here once (and used by the spectra):

- vertical profile z_v = (z_left + z_right)/2; cross-level c = z_right − z_left (the same sign
  as cant, so z_left = z_v − c/2 and z_right = z_v + c/2);
- alignment y_a = (y_left + y_right)/2; gauge widening g = y_left − y_right − nominal gauge
  (y_left = y_a + g/2, y_right = y_a − g/2).

Random profiles use the spectral representation on the FFT grid Ω_k = kΔΩ, ΔΩ = 2π/P (P the
period of the synthesised record): z(s) = Σ a_k cos(Ω_k s + φ_k) with a_k = √(2 S(Ω_k) ΔΩ)
for a one-sided S, φ_k uniform on [0, 2π), bins outside [2π/λ_max, 2π/λ_min] zero. The sum is
evaluated by one inverse real FFT, values and exact slopes, on a grid of λ_min/8 and read
back with cubic Hermite interpolation, which keeps the slope continuous and the cost per
point constant. The record repeats with period P ≥ the requested length.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from railride.errors import InputError
from railride.track.defects import Dip, Joint
from railride.track.profile import Pair, RailProfile
from railride.track.spectra import COMPONENTS, Spectrum, spectrum
from railride.track.tables import numeric_columns, read_rows

__all__ = [  # Dip and Joint (railride.track.defects) are reached from here too
    "Dip",
    "Joint",
    "LateralProfile",
    "MeasuredProfile",
    "ProfileSum",
    "RandomIrregularity",
    "synthesise",
]


@runtime_checkable
class LateralProfile(Protocol):
    """Lateral position of the left and right rails along the track (y left, m)."""

    def lateral(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rail lateral positions (m, y left) at distances ``s`` (m): (left, right)."""
        ...

    def lateral_slope(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Their slopes dy/ds (m/m) at ``s`` (m): (left, right)."""
        ...


class ProfileSum:
    """The sum of several profiles (vertical, and lateral for those that have it).

    Parameters
    ----------
    *profiles : RailProfile
        One or more profiles; their ``vertical`` (m) add, and the ``lateral`` (m) of those
        that are a `LateralProfile`.

    Raises
    ------
    InputError
        No profile given.

    Examples
    --------
    >>> two = ProfileSum(Dip(0.01, 1.0), Joint(5.0, 0.002, 1.0))
    >>> [round(float(z), 6) for z in two.vertical([1.0, 5.0])[0]], two.shortest_wavelength
    ([-0.01, -0.002], 1.0)
    """

    def __init__(self, *profiles: RailProfile):
        if not profiles:
            raise InputError("a sum of profiles needs at least one profile", key="profiles")
        self.profiles = profiles

    def _sum(self, method: str, s: npt.ArrayLike, members: Sequence[object]) -> Pair:
        s = np.asarray(s, dtype=float)
        left, right = np.zeros(s.shape), np.zeros(s.shape)
        for p in members:
            a, b = getattr(p, method)(s)
            left += a
            right += b
        return left, right

    def vertical(self, s: npt.ArrayLike) -> Pair:
        """Rail heights (m) at ``s`` (m): (left, right), summed."""
        return self._sum("vertical", s, self.profiles)

    def vertical_slope(self, s: npt.ArrayLike) -> Pair:
        """Rail slopes dz/ds (m/m) at ``s`` (m): (left, right), summed."""
        return self._sum("vertical_slope", s, self.profiles)

    def lateral(self, s: npt.ArrayLike) -> Pair:
        """Rail lateral positions (m, y left) at ``s`` (m): (left, right), summed."""
        return self._sum("lateral", s, [p for p in self.profiles if isinstance(p, LateralProfile)])

    def lateral_slope(self, s: npt.ArrayLike) -> Pair:
        """Their slopes dy/ds (m/m) at ``s`` (m)."""
        return self._sum(
            "lateral_slope", s, [p for p in self.profiles if isinstance(p, LateralProfile)]
        )

    @property
    def shortest_wavelength(self) -> float:
        """The shortest of the members' (m)."""
        return min(p.shortest_wavelength for p in self.profiles)

    @property
    def extent(self) -> tuple[float, float] | None:
        """Interval of s (m) outside which the rails are level, or None."""
        parts = [getattr(p, "extent", None) for p in self.profiles]
        extents = [part for part in parts if part is not None]
        if len(extents) < len(parts):
            return None
        return (min(p[0] for p in extents), max(p[1] for p in extents))


class _Table:
    """A sampled signal read back by cubic Hermite interpolation of values and slopes.

    Each interval stores its cubic in t = (s − s_i)/h (monomial form, one gather per
    coefficient). Uniform with ``period``: periodic, index arithmetic. Otherwise a sorted
    search; outside the samples the end value is held with zero slope."""

    def __init__(
        self, s: np.ndarray, values: np.ndarray, slopes: np.ndarray, period: float | None = None
    ):
        self.s, self.v, self.period = s, values, period
        h = np.diff(s)
        z0, z1, d0, d1 = values[:-1], values[1:], slopes[:-1] * h, slopes[1:] * h
        self.c = (z0, d0, 3 * (z1 - z0) - 2 * d0 - d1, 2 * (z0 - z1) + d0 + d1)
        self.inv_h = 1.0 / h
        self.dx = float(h[0])  # the spacing, when uniform (``period``)

    def _locate(self, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Interval index, t in it, and (not periodic) whether s lies inside the samples."""
        s = np.asarray(s, dtype=float)
        if self.period:
            q = (s - self.s[0]) / self.dx
            fl = np.floor(q)
            return (fl.astype(np.int64) % len(self.inv_h)), q - fl, None
        i = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, len(self.inv_h) - 1)
        x = (s - self.s.take(i)) * self.inv_h.take(i)
        return i, np.clip(x, 0.0, 1.0), (x >= 0.0) & (x <= 1.0)

    def value(self, s: npt.ArrayLike) -> np.ndarray:
        """The signal at ``s``."""
        i, t, _ = self._locate(s)
        c0, c1, c2, c3 = (c.take(i) for c in self.c)
        return ((c3 * t + c2) * t + c1) * t + c0

    def slope(self, s: npt.ArrayLike) -> np.ndarray:
        """Its slope at ``s``; zero outside the samples (not periodic)."""
        return self.value_and_slope(s)[1]

    def value_and_slope(self, s: npt.ArrayLike) -> Pair:
        """Value and slope at ``s`` from one search."""
        i, t, inside = self._locate(s)
        c0, c1, c2, c3 = (c.take(i) for c in self.c)
        rate = (((3.0 * c3) * t + 2.0 * c2) * t + c1) * self.inv_h.take(i)
        value = ((c3 * t + c2) * t + c1) * t + c0
        return value, (rate if inside is None else rate * inside)


class _TwoRail:
    """Rails built from the four components (vertical, alignment, cross_level, gauge)."""

    tables: dict[str, _Table]  # component name → its table (set by each subclass)

    def _get(self, name: str, s: npt.ArrayLike, kind: str) -> np.ndarray:
        table = self.tables.get(name)
        if table is None:
            return np.zeros(np.shape(s))
        return table.value(s) if kind == "value" else table.slope(s)

    def component(self, name: str, s: npt.ArrayLike) -> np.ndarray:
        """The named component (m) at ``s`` (m); zero if not synthesised or measured."""
        return self._get(name, s, "value")

    def component_slope(self, name: str, s: npt.ArrayLike) -> np.ndarray:
        """d(component)/ds (m/m) at ``s``."""
        return self._get(name, s, "slope")

    def component_and_slope(self, name: str, s: npt.ArrayLike) -> Pair:
        """The named component (m) and its slope (m/m) at ``s``, from one search."""
        table = self.tables.get(name)
        if table is None:
            return np.zeros(np.shape(s)), np.zeros(np.shape(s))
        return table.value_and_slope(s)

    def _pair(self, mean: str, diff: str, s: npt.ArrayLike, kind: str, sign: float) -> Pair:
        a = self._get(mean, s, kind)
        b = 0.5 * sign * self._get(diff, s, kind)
        return a + b, a - b

    def vertical(self, s: npt.ArrayLike) -> Pair:
        """Rail heights (m) at ``s`` (m): z_v ∓ c/2, (left, right)."""
        return self._pair("vertical", "cross_level", s, "value", -1.0)

    def vertical_slope(self, s: npt.ArrayLike) -> Pair:
        """Their slopes dz/ds (m/m)."""
        return self._pair("vertical", "cross_level", s, "slope", -1.0)

    def lateral(self, s: npt.ArrayLike) -> Pair:
        """Rail lateral positions (m, y left) at ``s`` (m): y_a ± g/2, (left, right)."""
        return self._pair("alignment", "gauge", s, "value", 1.0)

    def lateral_slope(self, s: npt.ArrayLike) -> Pair:
        """Their slopes dy/ds (m/m)."""
        return self._pair("alignment", "gauge", s, "slope", 1.0)


class RandomIrregularity(_TwoRail):
    """Random vertical profile, alignment, cross-level and gauge from one spectrum family
    and level; build with :func:`synthesise`. ``spectra``, ``band`` (λ_min, λ_max in m),
    ``seed``, ``period`` (m) and ``dx`` (m, the sampling step) describe it."""

    def __init__(
        self,
        tables: dict[str, _Table],
        spectra: dict[str, Spectrum],
        band: tuple[float, float],
        seed: int,
        period: float,
        dx: float,
    ):
        self.tables, self.spectra, self.band = tables, spectra, band
        self.seed, self.period, self.dx = seed, period, dx

    @property
    def shortest_wavelength(self) -> float:
        """λ_min of the band (m)."""
        return self.band[0]

    extent = None  # random irregularities do not end

    def samples(self, name: str) -> Pair:
        """A component on its synthesis grid, one period (for PSD estimates).

        Parameters
        ----------
        name : str
            One of the synthesised components.

        Returns
        -------
        s, values : ndarray, shape (n,)
            Positions (m) and the component (m).
        """
        table = self.tables[name]
        return table.s[:-1], table.v[:-1]


def synthesise(
    family: str,
    level: int | str,
    length: float,
    *,
    wavelength_min: float | None = None,
    wavelength_max: float | None = None,
    seed: int = 0,
    components: Sequence[str] = COMPONENTS,
    start: float = 0.0,
    points_per_wavelength: int = 8,
) -> RandomIrregularity:
    """Random irregularities from a spectrum family and level.

    Reproducible: the same ``seed`` gives the same profile, and each component has its own
    phase set (the same one whichever other components are requested).

    Parameters
    ----------
    family : str
        "fra" or "german" (`railride.track.spectra`).
    level : int or str
        FRA class 1–6, or German "low"/"high".
    length : float
        Record length at least (m), ≥ ``wavelength_max``; the record repeats with its
        period P ≥ length.
    wavelength_min, wavelength_max : float, optional
        The band (m); default the spectrum's validity band.
    seed : int, default 0
        The random phases' seed.
    components : sequence of str, default all four
        Of "vertical", "alignment", "cross_level", "gauge".
    start : float, default 0.0
        Where the record starts (m).
    points_per_wavelength : int, default 8
        Grid points per λ_min (≥ 4).

    Returns
    -------
    RandomIrregularity
        Values and slopes of each component anywhere (cubic Hermite between grid points).

    Raises
    ------
    InputError
        An unknown family or level, a band outside the spectrum's, a length shorter than
        λ_max, fewer than 4 points per wavelength.

    Examples
    --------
    The same seed, the same rails; the record repeats with its period:

    >>> a = synthesise("fra", 5, 400.0, seed=3, components=("vertical",))
    >>> b = synthesise("fra", 5, 400.0, seed=3, components=("vertical",))
    >>> bool(np.array_equal(a.vertical([10.0, 50.0])[0], b.vertical([10.0, 50.0])[0]))
    True
    >>> bool(np.isclose(a.component("vertical", 10.0), a.component("vertical", 10.0 + a.period)))
    True
    """
    specs = {c: spectrum(family, level, c, key="irregularity") for c in components}
    first = next(iter(specs.values()))
    lo, hi = first.band
    lam_min = lo if wavelength_min is None else float(wavelength_min)
    lam_max = hi if wavelength_max is None else float(wavelength_max)
    first.check_band(lam_min, lam_max, key="irregularity.wavelength")
    if not length >= lam_max:
        raise InputError(
            f"must be at least the longest wavelength {lam_max:g} m, got {length}",
            key="irregularity.length",
        )
    if points_per_wavelength < 4:
        raise InputError(
            "need at least 4 points per shortest wavelength",
            key="irregularity.points_per_wavelength",
        )
    dx_target = lam_min / points_per_wavelength
    n = 1 << math.ceil(math.log2(length / dx_target))
    period = n * dx_target
    dx = dx_target
    omega = 2.0 * np.pi * np.arange(n // 2 + 1) / period
    band = (omega >= 2 * np.pi / lam_max * (1 - 1e-12)) & (
        omega <= 2 * np.pi / lam_min * (1 + 1e-12)
    )
    band[0] = band[-1] = False
    d_omega = 2.0 * np.pi / period
    grid = start + dx * np.arange(n + 1)
    streams = dict(
        zip(COMPONENTS, np.random.SeedSequence(seed).spawn(len(COMPONENTS)), strict=True)
    )
    tables: dict[str, _Table] = {}
    for name, spec in specs.items():
        phase = np.random.default_rng(streams[name]).uniform(0.0, 2.0 * np.pi, omega.size)
        amp = np.zeros(omega.size)
        amp[band] = np.sqrt(2.0 * spec.psd(omega[band]) * d_omega)
        X = 0.5 * n * amp * np.exp(1j * phase)
        z = np.fft.irfft(X, n=n)
        dz = np.fft.irfft(1j * omega * X, n=n)
        tables[name] = _Table(grid, np.append(z, z[0]), np.append(dz, dz[0]), period=period)
    return RandomIrregularity(tables, specs, (lam_min, lam_max), seed, period, dx)


class MeasuredProfile(_TwoRail):
    """Irregularities measured along s, read from CSV by :meth:`from_csv`."""

    extent = None  # held at the end values beyond the samples

    def __init__(self, tables: dict[str, _Table], spacing: float, source: str | None = None):
        self.tables, self.source, self._spacing = tables, source, spacing

    @property
    def shortest_wavelength(self) -> float:
        """Twice the largest sample spacing (m): the shortest wavelength the samples resolve."""
        return 2.0 * self._spacing

    @classmethod
    def from_csv(cls, path: str | Path) -> MeasuredProfile:
        """Read measured irregularities from a CSV file. Values are held at the ends
        outside the measured range.

        Parameters
        ----------
        path : str or Path
            A CSV with a position column ``s_m`` (m) or ``km`` (km, from the first row)
            and irregularities in mm: per rail (``z_left_mm``, ``z_right_mm``,
            ``y_left_mm``, ``y_right_mm``) or as components (``vertical_mm``,
            ``cross_level_mm``, ``alignment_mm``, ``gauge_mm``).

        Returns
        -------
        MeasuredProfile
            The components (m), values and slopes anywhere.

        Raises
        ------
        InputError
            Fewer than two rows, no position or irregularity column, positions that do
            not increase, one rail of a pair, a component given twice, a non-number.
        """
        rows = read_rows(path)
        header = set(rows[0]) if rows else set()
        if len(rows) < 2:
            raise InputError("need at least two rows of samples", source=str(path))
        pos_key = "s_m" if "s_m" in header else "km" if "km" in header else None
        if pos_key is None:
            raise InputError(
                "needs a position column 's_m' (m) or 'km' (km)", source=str(path), key="s_m"
            )
        s = numeric_columns(path, rows, [pos_key])[pos_key] * (1000.0 if pos_key == "km" else 1.0)
        if pos_key == "km":
            s = s - s[0]
        if np.any(np.diff(s) <= 0):
            bad = int(np.argmax(np.diff(s) <= 0)) + 2
            raise InputError(
                "positions must increase", source=str(path), key=f"row {bad}.{pos_key}"
            )
        comps: dict[str, np.ndarray] = {}
        for pair, (a, b) in {
            ("vertical", "cross_level"): ("z_left_mm", "z_right_mm"),
            ("alignment", "gauge"): ("y_left_mm", "y_right_mm"),
        }.items():
            if a in header or b in header:
                if not (a in header and b in header):
                    raise InputError(
                        f"give both {a} and {b}", source=str(path), key=a if a not in header else b
                    )
                col = numeric_columns(path, rows, [a, b])
                left, right = col[a] / 1e3, col[b] / 1e3
                if pair[0] == "vertical":
                    comps.update(vertical=(left + right) / 2, cross_level=right - left)
                else:
                    comps.update(alignment=(left + right) / 2, gauge=left - right)
        for name in COMPONENTS:
            key = f"{name}_mm"
            if key in header:
                if name in comps:
                    raise InputError(
                        f"given twice (per rail and as {key})", source=str(path), key=key
                    )
                comps[name] = numeric_columns(path, rows, [key])[key] / 1e3
        if not comps:
            raise InputError(
                "no irregularity columns; expected z_left_mm/z_right_mm, vertical_mm, …",
                source=str(path),
            )
        tables = {name: _Table(s, v, np.gradient(v, s)) for name, v in comps.items()}
        return cls(tables, float(np.max(np.diff(s))), source=str(path))
