"""Track irregularity spectra: FRA classes 1–6 and the German (ERRI B176) low/high spectra.

Every spectrum here is a **one-sided** PSD S(Ω) in m²/(rad/m) of the spatial angular
frequency Ω = 2π/λ (rad/m): the variance over a band is ∫ S dΩ over Ω ≥ 0 only. The per-cycle
density is S(n) = 2π·S(Ω) (n = 1/λ, cycles/m); the density seen in time at speed v is S(Ω)/v.

Components and the sign of the two-rail quantities (see ``irregularities``):

- ``vertical``: mean height of the two rails (m);
- ``alignment``: mean lateral position of the two rails (m, y left);
- ``cross_level``: height of the right rail minus the left rail, **as a height difference**
  Δz (m), the same sign as cant;
- ``gauge``: gauge widening, the left rail's y minus the right rail's y, minus nominal (m).

Sources and status (flags as in ``docs/track.md``):

- FRA vertical and alignment: S = k·A·Ω_c² / (Ω²(Ω² + Ω_c²)), k = 0.25, A in cm²·rad/m
  (×1e-4 for m²·rad/m), table of A_v, A_a, Ω_s, Ω_c per class — verified against the public
  code pirao/compare_FRA_irregularities (``FRA_class.py``), which uses 1.524–304.8 m.
- FRA cross-level and gauge: 4k·A_v·Ω_c² / ((Ω² + Ω_c²)(Ω² + Ω_s²)) — **unverified** (recalled
  in the project's reference notes, not confirmed in a source); ``verified`` is False.
- German vertical and alignment: A·Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)); the high-disturbance
  values reproduce the ORE B176 "high level" table of the GENSYS TRC_IPSD manual at
  n = 0.02, 0.1 and 0.2 1/m to 4 digits — verified (high). The low-disturbance A values come
  from the reference notes (public code PowerSpectrum_German) and are not cross-checked.
- German cross-level (angle spectrum (A_v/b²)·Ω_c²Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²)),
  times (2b)² for Δz) and gauge: from the reference notes only — **unverified**.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import numpy.typing as npt

from railride.errors import InputError

COMPONENTS = ("vertical", "alignment", "cross_level", "gauge")

#: FRA constants: k (-), Ω_c (rad/m) and per class (A_v, A_a in cm²·rad/m, Ω_s in rad/m);
#: pirao/compare_FRA_irregularities FRA_class.py (class 1 worst, class 6 best).
FRA_K = 0.25
FRA_OMEGA_C = 0.8245
FRA_CLASSES = {
    "1": (1.2107, 3.3634, 0.6046),
    "2": (1.0181, 1.2107, 0.9308),
    "3": (0.6816, 0.4128, 0.8520),
    "4": (0.5376, 0.3027, 1.1312),
    "5": (0.2095, 0.0762, 0.8209),
    "6": (0.0339, 0.0339, 0.4380),
}
#: Wavelength band (m) of the FRA spectra as used by the public codes: 5–1000 ft.
FRA_BAND = (1.524, 304.8)

#: German / ERRI B176 constants (rad/m) and half the rail-centre distance b (m); the
#: reference notes (public code PowerSpectrum_German); Ω_c, Ω_r checked through the GENSYS
#: ORE B176 table (high level).
GERMAN_OMEGA_C = 0.8246
GERMAN_OMEGA_R = 0.0206
GERMAN_OMEGA_S = 0.4380
GERMAN_B = 0.75
#: Per level (A_v, A_a, A_g) in m·rad.
GERMAN_LEVELS = {
    "low": (4.032e-7, 2.119e-7, 5.32e-8),
    "high": (1.080e-6, 6.125e-7, 1.032e-7),
}
#: Wavelength band (m) accepted for the German spectra: the union of the bands used by the
#: public codes (0.5–80 m in PowerSpectrum_German, 3–150 m in TTB-2D). The band ERRI B176
#: itself states is not verified.
GERMAN_BAND = (0.5, 150.0)

_VERIFIED = {
    ("fra", "vertical"): True,
    ("fra", "alignment"): True,
    ("fra", "cross_level"): False,
    ("fra", "gauge"): False,
    ("german", "vertical"): True,
    ("german", "alignment"): True,
    ("german", "cross_level"): False,
    ("german", "gauge"): False,
}


@dataclass(frozen=True)
class Spectrum:
    """One irregularity spectrum, a one-sided PSD of the spatial angular frequency.

    Build it with `spectrum`, which checks the names.

    Attributes
    ----------
    family : {"fra", "german"}
        FRA track classes or the German (ERRI B176) spectra.
    level : str
        FRA class "1" (worst) to "6" (best), or German "low" / "high".
    component : {"vertical", "alignment", "cross_level", "gauge"}
        The two-rail quantity (module docstring for the signs).
    band : tuple of 2 floats
        Its validity (λ_min, λ_max) in m (`FRA_BAND`, `GERMAN_BAND`).
    verified : bool
        Whether formula and constants were confirmed in a source (module docstring).
    label : str
        Readable name ("FRA class 4 vertical").

    References
    ----------
    ORE B176, RP 1: *Bogies with steered or steering wheelsets*, Utrecht, 1989 (the German
    spectra). FRA spectra as coded in pirao/compare_FRA_irregularities, ``FRA_class.py``.

    Examples
    --------
    FRA class 4 vertical at Ω = 1 rad/m: 1e-4·k·A_v·Ω_c² / (Ω²(Ω² + Ω_c²)), k = 0.25,
    A_v = 0.5376 cm²·rad/m, Ω_c = 0.8245 rad/m:

    >>> s = Spectrum("fra", "4", "vertical")
    >>> s.label, s.band, s.verified
    ('FRA class 4 vertical', (1.524, 304.8), True)
    >>> round(float(s.psd(1.0)[()]) / (1e-4 * 0.25 * 0.5376 * 0.8245**2 / (1 + 0.8245**2)), 12)
    1.0
    """

    family: str
    level: str
    component: str

    @property
    def band(self) -> tuple[float, float]:
        return FRA_BAND if self.family == "fra" else GERMAN_BAND

    @property
    def verified(self) -> bool:
        return _VERIFIED[(self.family, self.component)] and (
            self.family == "fra" or self.level == "high"
        )

    @property
    def label(self) -> str:
        level = f"class {self.level}" if self.family == "fra" else self.level
        return (
            f"{self.family.upper() if self.family == 'fra' else 'German'} {level} {self.component}"
        )

    def psd(self, omega: npt.ArrayLike) -> np.ndarray:
        """One-sided PSD at spatial angular frequencies ``omega``.

        Parameters
        ----------
        omega : array_like
            Ω = 2π/λ (rad/m).

        Returns
        -------
        ndarray, shape of ``omega``
            S(Ω) (m²/(rad/m)); inf at Ω = 0 for the FRA vertical and alignment spectra.
        """
        w2 = np.asarray(omega, dtype=float) ** 2
        if self.family == "fra":
            a_v, a_a, omega_s = FRA_CLASSES[self.level]
            k, c2 = FRA_K, FRA_OMEGA_C**2
            with np.errstate(divide="ignore"):
                if self.component == "vertical":
                    return 1e-4 * k * a_v * c2 / (w2 * (w2 + c2))
                if self.component == "alignment":
                    return 1e-4 * k * a_a * c2 / (w2 * (w2 + c2))
            return 1e-4 * 4.0 * k * a_v * c2 / ((w2 + c2) * (w2 + omega_s**2))
        a_v, a_a, a_g = GERMAN_LEVELS[self.level]
        c2, r2, s2 = GERMAN_OMEGA_C**2, GERMAN_OMEGA_R**2, GERMAN_OMEGA_S**2
        base = c2 / ((w2 + r2) * (w2 + c2))
        if self.component == "vertical":
            return a_v * base
        if self.component == "alignment":
            return a_a * base
        if self.component == "cross_level":
            return (2.0 * GERMAN_B) ** 2 * (a_v / GERMAN_B**2) * base * w2 / (w2 + s2)
        return a_g * base * w2 / (w2 + s2)

    def check_band(
        self, wavelength_min: float, wavelength_max: float, key: str = "wavelength"
    ) -> None:
        """Refuse a wavelength band outside the spectrum's validity band.

        Parameters
        ----------
        wavelength_min, wavelength_max : float
            λ_min < λ_max (m).
        key : str, default "wavelength"
            The key named in errors.

        Raises
        ------
        InputError
            Not 0 < λ_min < λ_max, or a band outside `band`, naming ``key``.
        """
        lo, hi = self.band
        if not 0 < wavelength_min < wavelength_max:
            raise InputError(
                f"need 0 < shortest < longest wavelength, got {wavelength_min} and {wavelength_max} m",
                key=key,
            )
        if wavelength_min < lo * (1 - 1e-9) or wavelength_max > hi * (1 + 1e-9):
            raise InputError(
                f"band {wavelength_min:g}–{wavelength_max:g} m is outside the validity of the "
                f"{self.label} spectrum, {lo:g}–{hi:g} m",
                key=key,
            )

    def variance(self, wavelength_min: float, wavelength_max: float) -> float:
        """∫ S dΩ over the band between two wavelengths.

        Parameters
        ----------
        wavelength_min, wavelength_max : float
            The band (m).

        Returns
        -------
        float
            The variance (m²) of the irregularity in the band.
        """
        from scipy.integrate import quad  # here: scipy.integrate costs `import railride.track` 1 s

        w_lo, w_hi = 2 * np.pi / wavelength_max, 2 * np.pi / wavelength_min
        edges = np.geomspace(w_lo, w_hi, 17)
        return float(sum(quad(self.psd, a, b, limit=200)[0] for a, b in pairwise(edges)))


def spectrum(
    family: str, level: int | str, component: str = "vertical", key: str = "spectrum"
) -> Spectrum:
    """An irregularity spectrum by family, level and component.

    Parameters
    ----------
    family : {"fra", "german"}
        The spectrum family.
    level : int or str
        FRA track class 1–6, or German "low" / "high".
    component : str, default "vertical"
        "vertical", "alignment", "cross_level" or "gauge" (module docstring).
    key : str, default "spectrum"
        Named in the error for an unknown value.

    Returns
    -------
    Spectrum
        Its ``psd(omega)`` (m²/(rad/m)), validity ``band`` (m) and ``verified`` flag.

    Raises
    ------
    InputError
        An unknown family, level or component, naming ``key``.

    Examples
    --------
    FRA class 6 vertical, S(Ω) = k·A_v·Ω_c²/(Ω²(Ω² + Ω_c²)) with the published
    A_v = 0.0339 cm²·rad/m, Ω_c = 0.8245 rad/m, k = 0.25 (cm² → m²: 10⁻⁴):

    >>> s = spectrum("fra", 6)
    >>> s.label, s.band
    ('FRA class 6 vertical', (1.524, 304.8))
    >>> by_hand = 1e-4 * 0.25 * 0.0339 * 0.8245**2 / (1.0 * (1.0 + 0.8245**2))
    >>> bool(abs(s.psd(1.0) - by_hand) < 1e-20)
    True
    """
    fam = str(family).lower()
    lev = str(level).lower()
    if fam == "fra":
        if lev not in FRA_CLASSES:
            raise InputError(f"unknown FRA class {level!r}; expected 1–6", key=key)
    elif fam == "german":
        if lev not in GERMAN_LEVELS:
            raise InputError(
                f"unknown German spectrum level {level!r}; expected 'low' or 'high'", key=key
            )
    else:
        raise InputError(f"unknown spectrum {family!r}; expected 'fra' or 'german'", key=key)
    if component not in COMPONENTS:
        raise InputError(
            f"unknown irregularity component {component!r}; expected {COMPONENTS}", key=key
        )
    return Spectrum(fam, lev, component)


def parse_spectrum(text: str, key: str = "irregularity") -> tuple[str, str]:
    """Split a spectrum name into (family, level), validated.

    Parameters
    ----------
    text : str
        "fra:4", "fra4", "german:low", … (case and "-" for ":" accepted).
    key : str, default "irregularity"
        Named in the error.

    Returns
    -------
    tuple of (str, str)
        Family and level.

    Raises
    ------
    InputError
        A name that is not FAMILY:LEVEL or names no spectrum.

    Examples
    --------
    >>> parse_spectrum("FRA4"), parse_spectrum("german-low")
    (('fra', '4'), ('german', 'low'))
    """
    t = text.strip().lower().replace("-", ":")
    if ":" in t:
        fam, lev = t.split(":", 1)
    elif t.startswith("fra"):
        fam, lev = "fra", t[3:]
    else:
        raise InputError(
            f"expected FAMILY:LEVEL such as 'fra:4' or 'german:low', got {text!r}", key=key
        )
    spectrum(fam, lev, key=key)
    return fam, lev
