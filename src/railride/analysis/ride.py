"""Ride comfort from an acceleration PSD: ISO 2631-1 / EN 12299 weighted rms, Sperling Wz
(integral family) and an estimate of the EN 12299 mean comfort N_MV.

Inputs are one-sided acceleration PSDs G(f) in (m/s²)²/Hz on a grid f (Hz); the
weightings are the analogue ISO 8041-1 responses (`railride.comfort.weighting`).

- weighted rms a_w = √∫|W(f)|² G df;
- Sperling, integral family (docs/comfort-sperling.md): Wz = (2·10⁴·∫ G B² df)^(1/6.67)
  over the band (0.5–30 Hz by default, as `railride.comfort.wz_integral`);
- N_MV = 6·√(a_XP95² + a_YP95² + a_ZP95²) with a_P95 the 95th percentile of the 5 s rms of
  the weighted floor acceleration (Wd on x, y; Wb on z). For a stationary Gaussian record
  the 5 s mean square m̂ has mean σ² and variance (4/T)∫₀ᵀ (1 − τ/T) R(τ)² dτ, R the
  autocorrelation of the weighted PSD (one inverse FFT); m̂ is taken as Gamma-distributed
  with those two moments (Satterthwaite). EN 12299 takes a_P95 over a zone of n = 60
  blocks (5 min) as a sample percentile (linear between order statistics); its expectation
  over independent blocks, E[(1 − r)·√m̂_(k) + r·√m̂_(k+1)] with k + r = 1 + 0.95·(n − 1),
  is what is returned (the order statistic U_(k) ~ Beta(k, n + 1 − k) of the uniforms,
  averaged over 200 of its equal-probability quantiles); with ``zone_blocks=None`` the
  population quantile √F⁻¹(0.95). Gamma quantiles by the Wilson–Hilferty cube-root normal
  form, F⁻¹(u) = shape·scale·(1 − 1/(9·shape) + z_u/√(9·shape))³ (relative error
  < 1.5·10⁻³ from the median to the 99th percentile for shape ≥ 5, tested against scipy;
  below shape 5 scipy's exact quantile). This needs a uniform grid from f = 0.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import stats

from railride.comfort.en12299 import BLOCK_S, FLOOR_WEIGHTING, ZONE_BLOCKS
from railride.comfort.sperling import EXPONENT, weighting_b
from railride.comfort.weighting import analog_response
from railride.errors import InputError

SPERLING_BAND = (0.5, 30.0)  # Hz, as railride.comfort.wz_integral
PERCENTILE = 0.95
ORDER_NODES = 200
WILSON_HILFERTY_SHAPE = 5.0


@lru_cache(maxsize=32)
def _gain2(kind: str, name: str, f_bytes: bytes) -> np.ndarray:
    """|W|² of weighting ``name`` (kind "iso:<variant>") or B² ("sperling") on a grid, cached:
    a speed sweep evaluates the same grid again and again."""
    f = np.frombuffer(f_bytes)
    gain = np.zeros(f.shape)
    positive = f > 0
    if kind == "sperling":
        gain[positive] = weighting_b(f[positive], name) ** 2
    else:
        gain[positive] = np.abs(analog_response(name, f[positive], kind[4:])) ** 2
    return gain


def weighted_psd(f, psd, weighting: str, variant: str = "iso8041") -> np.ndarray:
    """|W(f)|²·G(f): the PSD after an ISO 8041-1 weighting.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz).
    psd : array_like, shape (..., n_f)
        One-sided acceleration PSD G(f) ((m/s²)²/Hz).
    weighting : str
        "Wb", "Wd", … (`railride.comfort.weighting`).
    variant : str, default "iso8041"
        The weighting's variant (`railride.comfort.weighting`).

    Returns
    -------
    ndarray, shape (..., n_f)
        The weighted PSD ((m/s²)²/Hz); zero at f = 0.

    References
    ----------
    ISO 8041-1:2017, Human response to vibration — Measuring instrumentation — Part 1:
    General purpose vibration meters (the weightings).
    """
    f = np.ascontiguousarray(f, dtype=float)
    return _gain2(f"iso:{variant}", weighting, f.tobytes()) * np.asarray(psd, dtype=float)


def _integral(f, psd) -> np.ndarray:
    return np.trapezoid(np.asarray(psd, dtype=float), np.asarray(f, dtype=float), axis=-1)


def weighted_rms(f, psd, weighting: str, variant: str = "iso8041") -> np.ndarray:
    """Frequency-weighted rms a_w = √∫|W(f)|² G df of the acceleration with PSD ``psd``.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz).
    psd : array_like, shape (..., n_f)
        One-sided acceleration PSD G(f) ((m/s²)²/Hz).
    weighting : str
        "Wb", "Wd", … (`railride.comfort.weighting`).
    variant : str, default "iso8041"
        The weighting's variant (`railride.comfort.weighting`).

    Returns
    -------
    ndarray, shape (...)
        a_w (m/s²).

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements.
    """
    return np.sqrt(_integral(f, weighted_psd(f, psd, weighting, variant)))


def sperling_wz(f, psd, direction: str = "vertical", band=SPERLING_BAND) -> np.ndarray:
    """Sperling Wz, integral family: (2·10⁴·∫ G B² df)^(1/6.67) over ``band``.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz).
    psd : array_like, shape (..., n_f)
        One-sided acceleration PSD G(f) ((m/s²)²/Hz).
    direction : {"vertical", "lateral"}, default "vertical"
        Which of Sperling's B weightings.
    band : tuple of 2 floats, default (0.5, 30.0)
        Integration band (Hz), as `railride.comfort.wz_integral`.

    Returns
    -------
    ndarray, shape (...)
        Wz (-).

    References
    ----------
    E. Sperling, "Verfahren zur Beurteilung der Laufeigenschaften von Eisenbahnwagen",
    Organ für die Fortschritte des Eisenbahnwesens, 1941 (docs/comfort-sperling.md).
    """
    f = np.ascontiguousarray(f, dtype=float)
    inside = (f >= band[0]) & (f <= band[1])
    b2 = np.where(inside, _gain2("sperling", direction, f.tobytes()), 0.0)
    return (2.0e4 * _integral(f, np.asarray(psd) * b2)) ** EXPONENT


def block_rms_p95(
    f,
    weighted,
    block: float = BLOCK_S,
    q: float = PERCENTILE,
    zone_blocks: int | None = ZONE_BLOCKS,
) -> float:
    """The ``q`` percentile of the ``block``-s rms of a Gaussian record (module docstring).

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz), uniform from 0 Hz, step ≤ 1/(2·block).
    weighted : array_like, shape (n_f,)
        The weighted acceleration PSD ((m/s²)²/Hz).
    block : float, default `BLOCK_S`
        Block length (s).
    q : float, default 0.95
        The percentile, as a fraction.
    zone_blocks : int or None, default `ZONE_BLOCKS`
        5 s blocks per zone (60: 5 min); None: the population quantile.

    Returns
    -------
    float
        The expected sample percentile of the block rms over a zone (m/s²).

    Raises
    ------
    InputError
        A grid not uniform from 0 Hz, or too coarse for the block, naming ``f``.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (a_P95 and N_MV). F. E. Satterthwaite, "An approximate distribution of
    estimates of variance components", Biometrics Bulletin 2(6), 110–114, 1946 (the
    two-moment Gamma).
    """
    f = np.asarray(f, dtype=float)
    df = f[1] - f[0]
    if f[0] != 0.0 or not np.allclose(np.diff(f), df, rtol=1e-9, atol=0.0):
        raise InputError("the N_MV estimate needs a uniform frequency grid from 0 Hz", key="f")
    G = np.asarray(weighted, dtype=float)
    n = 2 * (f.size - 1)
    X = G * (df * n / 2.0)  # irfft: R(τ_m) = Σ_k w_k G_k cos(2π f_k τ_m) Δf, trapezoid weights
    R = np.fft.irfft(X, n=n, axis=-1)  # τ_m = m/(n·Δf); the period 1/Δf must exceed the block
    if 1.0 / df < 2 * block:
        raise InputError(
            f"frequency step {df:g} Hz too coarse for {block:g} s blocks; need "
            f"≤ {1 / (2 * block):g} Hz",
            key="f",
        )
    dtau = 1.0 / (n * df)
    m = int(np.floor(block / dtau))
    tau = np.arange(m + 1) * dtau
    mean = R[..., 0]
    var = 4.0 / block * np.trapezoid((1 - tau / block) * R[..., : m + 1] ** 2, tau, axis=-1)
    shape, scale = mean**2 / var, var / mean
    z, weights = _order_nodes(q, zone_blocks)
    rms_at = np.sqrt(gamma_quantile(z, shape, scale))
    return float(np.sum(weights * rms_at))


def gamma_quantile(z, shape, scale):
    """The Gamma(shape, scale) quantile at the standard normal quantile z: Wilson–Hilferty
    for shape ≥ 5, scipy's exact inverse below.

    Parameters
    ----------
    z : array_like
        Standard normal quantiles.
    shape : float
        Gamma shape k (-).
    scale : float
        Gamma scale θ (unit of the variable).

    Returns
    -------
    ndarray
        F⁻¹(Φ(z)), the shape of ``z``.

    References
    ----------
    E. B. Wilson and M. M. Hilferty, "The distribution of chi-square", Proceedings of the
    National Academy of Sciences 17(12), 684–688, 1931.

    Examples
    --------
    At shape 50 the cube-root form is within 3·10⁻⁵ of the exact 95th percentile:

    >>> from scipy import stats
    >>> z = stats.norm.ppf(0.95)
    >>> exact = stats.gamma.ppf(0.95, 50.0, scale=0.02)
    >>> bool(abs(gamma_quantile(z, 50.0, 0.02) / exact - 1) < 3e-5)
    True
    """
    if shape < WILSON_HILFERTY_SHAPE:
        return stats.gamma.ppf(stats.norm.cdf(z), shape, scale=scale)
    c = 1.0 / (9.0 * shape)
    return shape * scale * np.maximum(1.0 - c + np.asarray(z) * np.sqrt(c), 0.0) ** 3


@lru_cache(maxsize=8)
def _order_nodes(q: float, zone_blocks: int | None):
    """Normal quantiles and weights whose weighted sum of g(F⁻¹) is the expected sample
    percentile of a zone (module doc); one node, the population quantile, for None."""
    if zone_blocks is None:
        return np.array([stats.norm.ppf(q)]), np.array([1.0])
    position = 1.0 + q * (zone_blocks - 1)  # 1-based rank of numpy's "linear" percentile
    k = int(np.floor(position))
    frac = position - k
    p = (np.arange(ORDER_NODES) + 0.5) / ORDER_NODES
    nodes = [
        stats.norm.ppf(stats.beta.ppf(p, r, zone_blocks + 1 - r))
        for r in (k, min(k + 1, zone_blocks))
    ]
    weights = np.concatenate(
        [np.full(ORDER_NODES, (1 - frac) / ORDER_NODES), np.full(ORDER_NODES, frac / ORDER_NODES)]
    )
    return np.concatenate(nodes), weights


def n_mv(
    f, floor_psd: dict, variant: str = "iso8041", zone_blocks: int | None = ZONE_BLOCKS
) -> float:
    """N_MV = 6·√(a_XP95² + a_YP95² + a_ZP95²) estimated from floor acceleration PSDs.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz), uniform from 0 Hz.
    floor_psd : dict of str to array_like, shape (n_f,)
        Unweighted floor acceleration PSD ((m/s²)²/Hz) per axis "x", "y", "z"; a missing
        axis counts as still.
    variant : str, default "iso8041"
        The variant of the vertical weighting Wb.
    zone_blocks : int or None, default `ZONE_BLOCKS`
        5 s blocks per zone (60: 5 min); None: the population quantile.

    Returns
    -------
    float
        N_MV (-).

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation.
    """
    total = 0.0
    for axis, psd in floor_psd.items():
        name = FLOOR_WEIGHTING[axis]
        weighted = weighted_psd(f, psd, name, variant if axis == "z" else "iso8041")
        total += block_rms_p95(f, weighted, zone_blocks=zone_blocks) ** 2
    return float(6.0 * np.sqrt(total))


def ride_indices(
    f, psd, direction: str, variant: str = "iso8041", zone_blocks: int | None = ZONE_BLOCKS
) -> dict:
    """Weighted rms, Sperling Wz and the N_MV estimate of one floor acceleration.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz), uniform from 0 Hz.
    psd : array_like, shape (n_f,)
        One-sided acceleration PSD ((m/s²)²/Hz).
    direction : {"y", "z"}
        Lateral or vertical.
    variant : str, default "iso8041"
        The variant of the vertical weighting Wb.
    zone_blocks : int or None, default `ZONE_BLOCKS`
        5 s blocks per zone (60: 5 min); None: the population quantile.

    Returns
    -------
    dict
        "rms" and "weighted_rms" (m/s²), "weighting" (its name), "sperling_integral" (-)
        and "n_mv" (-).
    """
    name = FLOOR_WEIGHTING[direction]
    return {
        "rms": float(np.sqrt(max(float(_integral(f, psd)), 0.0))),
        "weighting": name,
        "weighted_rms": float(
            weighted_rms(f, psd, name, variant if direction == "z" else "iso8041")
        ),
        "sperling_integral": float(
            sperling_wz(f, psd, "vertical" if direction == "z" else "lateral")
        ),
        "n_mv": n_mv(f, {direction: psd}, variant, zone_blocks),
    }
