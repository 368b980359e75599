"""Output spectra on the track spectra at a speed: S_y(f) = Σ_c H_c(f) S_c(f) H_c(f)ᴴ.

The track components (vertical level, cross level, alignment) are synthesised with
independent phases (`railride.track.irregularities`), so their cross-spectra are zero and
the input spectral matrix is diagonal in components. The two rails are coherent through
the vertical level and differ by the cross level: with S_v and S_c the spectra,
S_left = S_right = S_v + S_c/4 and the coherence between them
γ² = ((S_v − S_c/4)/(S_v + S_c/4))² — it follows from the component gains.

Units: track spectra are one-sided in m²/(rad/m) of Ω = 2π/λ (`railride.track.spectra`);
at speed V the time PSD is one-sided S(f) = S(Ω)·2π/V (m²/Hz) at Ω = 2πf/V, zero outside
the spectrum's wavelength band [λ_min, λ_max] ↔ [V/λ_max, V/λ_min] Hz.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from railride.track.spectra import Spectrum


def time_psd(
    spec: Spectrum, speed: float, f, band: tuple[float, float] | None = None
) -> np.ndarray:
    """One-sided PSD seen in time at ``speed``: S(f) = S(Ω)·2π/V at Ω = 2πf/V.

    Parameters
    ----------
    spec : Spectrum
        The track spectrum, one-sided in m²/(rad/m).
    speed : float
        V (m/s).
    f : array_like, shape (n_f,)
        Frequencies (Hz).
    band : tuple of 2 floats, optional
        (λ_min, λ_max) in m; the spectrum's validity band if omitted.

    Returns
    -------
    ndarray, shape (n_f,)
        The PSD (m²/Hz), zero outside [V/λ_max, V/λ_min].

    Examples
    --------
    FRA class 4 at 30 m/s: its band 1.524–304.8 m is 0.098–19.7 Hz.

    >>> import numpy as np
    >>> from railride.track.spectra import Spectrum
    >>> s = Spectrum("fra", "4", "vertical")
    >>> G = time_psd(s, 30.0, [0.05, 1.0, 30.0])
    >>> G[[0, 2]].tolist(), bool(np.isclose(G[1], s.psd(2 * np.pi / 30.0) * 2 * np.pi / 30.0))
    ([0.0, 0.0], True)
    """
    f = np.asarray(f, dtype=float)
    lam_min, lam_max = band or spec.band
    inside = (f >= speed / lam_max * (1 - 1e-12)) & (f <= speed / lam_min * (1 + 1e-12))
    out = np.zeros(f.shape)
    omega = 2 * np.pi * f[inside] / speed
    out[inside] = spec.psd(omega) * 2 * np.pi / speed
    return out


def output_psd(responses: dict, spectra: dict, speed: float, f, band=None) -> np.ndarray:
    """Cross-spectral matrix of the outputs, S_y = Σ_c H_c S_c H_cᴴ (module docstring).

    Parameters
    ----------
    responses : dict of str to ndarray, shape (n_outputs, n_f)
        Per track component, the outputs' response per m of it (output unit per m).
    spectra : dict of str to Spectrum
        Per component its spectrum; components left out are perfect.
    speed : float
        Speed (m/s).
    f : array_like, shape (n_f,)
        Frequencies (Hz).
    band : tuple of 2 floats, optional
        (λ_min, λ_max) in m; each spectrum's validity band if omitted.

    Returns
    -------
    ndarray of complex, shape (n_outputs, n_outputs, n_f)
        One-sided, in (output unit)²/Hz.
    """
    S: Any = 0.0  # the array from the first component on
    for component, spec in spectra.items():
        H = responses[component]
        S = S + np.einsum("if,jf->ijf", H, H.conj()) * time_psd(spec, speed, f, band)
    return S


def auto_psd(S: np.ndarray) -> np.ndarray:
    """The real auto-spectra (diagonal) of a cross-spectral matrix.

    Parameters
    ----------
    S : ndarray of complex, shape (n, n, n_f)
        A cross-spectral matrix (`output_psd`).

    Returns
    -------
    ndarray, shape (n, n_f)
        S[i, i, :], real.
    """
    return np.real(np.einsum("iif->if", S))


def rms(f, psd, band: tuple[float, float] | None = None) -> np.ndarray:
    """√∫ psd df (trapezoid) over ``band``, along the last axis.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz).
    psd : array_like, shape (..., n_f)
        One-sided PSD (unit²/Hz).
    band : tuple of 2 floats, optional
        (f_low, f_high) in Hz; all of ``f`` if omitted.

    Returns
    -------
    ndarray, shape (...)
        The rms, in the unit.

    Examples
    --------
    A flat 0.01 (m/s²)²/Hz over 0–10 Hz: √0.1 m/s².

    >>> import numpy as np
    >>> f = np.linspace(0.0, 10.0, 1001)
    >>> round(float(rms(f, np.full(f.size, 0.01))), 6)
    0.316228
    """
    f = np.asarray(f, dtype=float)
    psd = np.asarray(psd, dtype=float)
    if band is not None:
        psd = np.where((f >= band[0]) & (f <= band[1]), psd, 0.0)
    return np.sqrt(np.trapezoid(psd, f, axis=-1))
