"""ISO 8041-1 weightings, the digital design and its check against the Table 5 tolerances.

Design "matched" (the default):

- the high-pass and step stages are bilinear transforms pre-warped at their own corner
  (f1, and √(f5·f6)); both are flat towards Nyquist, where the bilinear map is exact;
- the low-pass stages (H_l and H_t), which fall towards Nyquist, share one digital section
  set: poles by the matched-z map z = exp(p/fs), zeros by a weighted least-squares fit of
  the squared magnitude over ft1/10 … fs/2 (central region weighted ×10), then spectral
  factorisation (minimum phase).

Design "bilinear": every stage by the bilinear transform pre-warped at its corner.

`tolerance_check` compares a design with the analog factor
(`railride.comfort.weighting_analog.weighting_factor`) region by region. The user-facing
functions (`digital_sos`, `WeightingFilter`, `apply_weighting`) are in
`railride.comfort.weighting`.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np
from scipy import signal

from railride.comfort.weighting_analog import (
    TRANSITION_FREQUENCIES,
    TWO_PI,
    WeightingParameters,
    _stages,
    canonical_name,
    parameters,
    weighting_factor,
)

# ISO 8041-1 Table 5 tolerance on the weighting factor, as (lower, upper) relative deviation.
TOLERANCE_CENTRAL = (-0.11, 0.12)
TOLERANCE_SKIRTS = (-0.21, 0.26)
TOLERANCE_TAILS = (-1.0, 0.26)


def _bilinear_stage(
    num: np.ndarray, den: np.ndarray, corner: float, fs: float, prewarp: bool
) -> np.ndarray:
    """One analog biquad -> one SOS row by the bilinear transform, pre-warped at `corner`."""
    c = 2.0 * fs
    if prewarp and corner < 0.45 * fs:
        wd = TWO_PI * corner
        c = wd / math.tan(wd / (2.0 * fs))
    b, a = signal.bilinear(np.pad(num, (3 - len(num), 0)), den, fs=c / 2.0)
    return np.r_[b / a[0], a / a[0]]


def _matched_lowpass_chain(
    stages: list[tuple[str, np.ndarray, np.ndarray, float]],
    p: WeightingParameters,
    name: str,
    fs: float,
) -> np.ndarray:
    """SOS rows for the product of the low-pass stages: matched-z poles, LSQ-fitted zeros."""
    ft1, ft2, ft3, _ = TRANSITION_FREQUENCIES[name]
    analog_poles = np.concatenate([np.roots(den) for _, _, den, _ in stages])
    poles = np.exp(analog_poles / fs)
    a = np.real(np.poly(poles))
    m = len(a) - 1
    f = np.geomspace(ft1 / 10.0, fs / 2.0, 600)
    theta = TWO_PI * f / fs
    s = 1j * TWO_PI * f
    h_analog = np.ones_like(s)
    for _, num, den, _ in stages:
        h_analog = h_analog * np.polyval(num, s) / np.polyval(den, s)
    z_inv = np.exp(-1j * theta)
    target = np.abs(h_analog) ** 2 * np.abs(np.polyval(a[::-1], z_inv)) ** 2
    dc_target = a.sum() ** 2  # every low-pass stage has unit gain at DC
    # |B(e^jθ)|² = c0 + Σ_k c_k cos kθ, with c0 fixed by the DC value; relative-error LSQ.
    cosines = np.cos(np.outer(theta, np.arange(1, m + 1)))
    weight = np.where((f >= ft2) & (f <= ft3), 10.0, 1.0)
    lhs = (cosines - 1.0) / target[:, None] * weight[:, None]
    rhs = (1.0 - dc_target / target) * weight
    c = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    laurent = np.r_[c[::-1] / 2.0, dc_target - c.sum(), c / 2.0]
    roots = np.roots(laurent)
    zeros = roots[np.argsort(np.abs(roots))][:m]
    gain = float(np.real(np.prod(1.0 - poles) / np.prod(1.0 - zeros)))
    return signal.zpk2sos(zeros, poles, gain)


@lru_cache(maxsize=256)
def _design(name: str, fs: float, variant: str, design: str) -> np.ndarray:
    p = parameters(name, variant)
    stages = _stages(p)
    if design == "bilinear":
        rows = [
            _bilinear_stage(num, den, corner, fs, prewarp=True) for _, num, den, corner in stages
        ]
        sos = np.array(rows)
    else:
        rows = [
            _bilinear_stage(num, den, corner, fs, prewarp=True)
            for kind, num, den, corner in stages
            if kind != "lowpass"
        ]
        lowpass = [st for st in stages if st[0] == "lowpass"]
        sos = np.vstack([np.array(rows), _matched_lowpass_chain(lowpass, p, name, fs)])
    sos[0, :3] *= p.k
    return sos


def tolerance_check(
    name: str, fs: float, variant: str = "iso8041", design: str = "matched", points: int = 3000
) -> dict[str, Any]:
    """Relative deviation |H_digital|/|H_analog| − 1 per ISO 8041-1 region, and the verdict.

    Works below the minimum rate too (that is how `MINIMUM_RATE` was found).

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    fs : float
        Sampling rate (Hz).
    variant : str, default "iso8041"
        Parameter set.
    design : {"matched", "bilinear"}, default "matched"
        Analog-to-digital design.
    points : int, default 3000
        Frequencies checked, log-spaced over ft1/10 … fs/2.

    Returns
    -------
    dict
        "fs", "ok", "covered" (fs/2 ≥ ft3) and (min, max) deviations for "central",
        "skirts" and "tails".

    Examples
    --------
    >>> tolerance_check("Wk", 400.0)["ok"]
    True
    """
    key = canonical_name(name)
    ft1, ft2, ft3, ft4 = TRANSITION_FREQUENCIES[key]
    sos = _design(key, float(fs), variant, design).copy()
    f = np.unique(
        np.r_[
            np.geomspace(ft1 / 10.0, fs / 2.0, points), np.linspace(fs / 4.0, fs / 2.0, points // 3)
        ]
    )
    _, h = signal.sosfreqz(sos, worN=f, fs=fs)
    dev = np.abs(h) / weighting_factor(key, f, variant) - 1.0
    central = (f >= ft2) & (f <= ft3)
    tails = (f <= ft1) | (f >= ft4)
    skirts = ~central & ~tails
    result: dict[str, Any] = {"fs": float(fs), "covered": bool(fs / 2.0 >= ft3)}
    ok = result["covered"]
    for region, mask, (lo, hi) in (
        ("central", central, TOLERANCE_CENTRAL),
        ("skirts", skirts, TOLERANCE_SKIRTS),
        ("tails", tails, TOLERANCE_TAILS),
    ):
        if mask.any():
            d = dev[mask]
            result[region] = (float(d.min()), float(d.max()))
            ok = ok and bool(d.min() >= lo and d.max() <= hi)
        else:
            result[region] = None
    result["ok"] = ok
    return result
