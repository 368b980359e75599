"""Track irregularities: random profiles from spectra, measured profiles, sums of profiles
(the discrete defects `Dip` and `Joint` are in `railride.track.defects`, the measured
profiles in `railride.track.measured`, the sampled tables both random and measured ones
read back in `railride.track.sampled`; all reached from here too).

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
from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from railride.errors import InputError
from railride.track.defects import Dip, Joint
from railride.track.measured import MeasuredProfile
from railride.track.profile import Pair, RailProfile
from railride.track.sampled import _Table, _TwoRail
from railride.track.spectra import COMPONENTS, Spectrum, spectrum

__all__ = [  # Dip, Joint (railride.track.defects), MeasuredProfile (.measured) reached from here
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
        """Rail heights at ``s``: the members' heights summed.

        Parameters
        ----------
        s : array_like, shape (n,)
            Distances along the track (m).

        Returns
        -------
        left, right : ndarray, shape (n,)
            Heights of the left and right rails (m, z up).
        """
        return self._sum("vertical", s, self.profiles)

    def vertical_slope(self, s: npt.ArrayLike) -> Pair:
        """Rail slopes at ``s``: the members' slopes summed.

        Parameters
        ----------
        s : array_like, shape (n,)
            Distances along the track (m).

        Returns
        -------
        left, right : ndarray, shape (n,)
            Slopes dz/ds of the left and right rails (m/m).
        """
        return self._sum("vertical_slope", s, self.profiles)

    def lateral(self, s: npt.ArrayLike) -> Pair:
        """Rail lateral positions at ``s``: those of the members that are a `LateralProfile`,
        summed (zero when none is).

        Parameters
        ----------
        s : array_like, shape (n,)
            Distances along the track (m).

        Returns
        -------
        left, right : ndarray, shape (n,)
            Lateral positions of the left and right rails (m, y left).
        """
        return self._sum("lateral", s, [p for p in self.profiles if isinstance(p, LateralProfile)])

    def lateral_slope(self, s: npt.ArrayLike) -> Pair:
        """Rail lateral slopes at ``s``: those of the members that are a `LateralProfile`,
        summed (zero when none is).

        Parameters
        ----------
        s : array_like, shape (n,)
            Distances along the track (m).

        Returns
        -------
        left, right : ndarray, shape (n,)
            Slopes dy/ds of the left and right rails (m/m).
        """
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


class RandomIrregularity(_TwoRail):
    """Random vertical profile, alignment, cross-level and gauge from one spectrum family
    and level; build with :func:`synthesise`.

    Parameters
    ----------
    tables : dict of str to _Table
        Component name (`railride.track.spectra.COMPONENTS`) → its periodic table of
        values (m) and slopes (m/m) on the synthesis grid.
    spectra : dict of str to Spectrum
        Component name → the one-sided spectrum it was synthesised from.
    band : tuple of 2 float
        λ_min, λ_max (m): the wavelengths synthesised.
    seed : int
        Seed of the random phases.
    period : float
        Period of the record (m): it repeats after this distance.
    dx : float
        Sampling step of the synthesis grid (m).
    """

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
