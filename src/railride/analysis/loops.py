"""Open-loop analysis of the sampled control loops: loop gains, gain and phase margins,
sensitivity peaks; L(f) is what a Bode or Nyquist diagram draws (`railride.analysis.plots.bode`).

Active suspension: the discrete plant ξ' = Φξ + Γu, y = Cξ + Du (actuator lags and the
Padé sensor delay are states of it, `railride.control.plant`) and a linear controller
(`railride.control.linear.LinearForm`, u = K(z)·m, m = z⁻¹y: the loop reads the previous
step). Broken at the plant input, the loop gain for negative feedback is

    L(z) = −K(z)·z⁻¹·P(z),  P = C(zI − Φ)⁻¹Γ + D,  K = C_c(zI − A_c)⁻¹B_c + D_c,  z = e^(j2πf·dt),

a matrix over the actuators. Input sensitivity S = (I + L)⁻¹; its largest singular value's
peak M_s bounds the margins of any loop: GM ≥ M_s/(M_s − 1), PM ≥ 2·asin(1/(2M_s)). Loop
at a time: channel i broken with the others closed sees L_i = 1/S_ii − 1.

Tilt loop: `railride.control.tilt_margins.loop_gain` (the same loop function its margins
use); margins here by `railride.control.tilt_margins.crossover_margins`.
"""

from __future__ import annotations

import math

import numpy as np

from railride.control.linear import LinearForm, loop_stability
from railride.control.tilt_margins import LOWEST_HZ, N_FREQUENCIES, crossover_margins


def frequencies(dt: float, n: int = N_FREQUENCIES) -> np.ndarray:
    """Log grid from `LOWEST_HZ` to below the Nyquist frequency of step ``dt``.

    Parameters
    ----------
    dt : float
        Step (s).
    n : int, default `N_FREQUENCIES`
        Points of the grid up to and with the Nyquist frequency (which is dropped).

    Returns
    -------
    ndarray, shape (n − 1,)
        Frequencies (Hz).

    Examples
    --------
    >>> frequencies(0.01, 5).round(4).tolist()
    [0.001, 0.015, 0.2236, 3.3437]
    """
    return np.geomspace(LOWEST_HZ, 0.5 / dt, n)[:-1]


def _discrete_response(A, B, C, D, z) -> np.ndarray:
    """C(zI − A)⁻¹B + D, (n_out, n_in, n_z), by the eigenvectors of A."""
    if A.shape[0] == 0:
        return np.repeat(D[:, :, None], z.size, axis=2).astype(complex)
    lam, V = np.linalg.eig(A)
    CV, ViB = C @ V, np.linalg.solve(V, B)
    return np.einsum("oi,iz,ic->ocz", CV, 1.0 / (z[None, :] - lam[:, None]), ViB) + D[:, :, None]


def active_loop(d, commands: np.ndarray, form: LinearForm, f) -> np.ndarray:
    """L(e^(j2πf·dt)) of the active suspension, broken at the plant input (module docstring).

    Parameters
    ----------
    d : DiscreteModel
        The discrete plant.
    commands : ndarray of int, shape (n_u,)
        Its command columns (actuator forces).
    form : LinearForm
        The controller, reading all of ``d``'s output rows (`ActiveSuspension.linear`).
    f : array_like, shape (n_f,)
        Frequencies (Hz), below the Nyquist frequency.

    Returns
    -------
    ndarray of complex, shape (n_u, n_u, n_f)
        The loop gain matrix (N/N).
    """
    z = np.exp(2j * np.pi * np.asarray(f, dtype=float) * d.dt)
    read = np.flatnonzero(np.any(form.Bc != 0, axis=0) | np.any(form.Dc != 0, axis=0))
    P = _discrete_response(d.Phi, d.Gamma[:, commands], d.C[read], d.D[read][:, commands], z)
    K = _discrete_response(form.Ac, form.Bc[:, read], form.Cc, form.Dc[:, read], z)
    return -np.einsum("umz,mcz->ucz", K, P) / z


def sensitivity(L: np.ndarray) -> np.ndarray:
    """Input sensitivity S = (I + L)⁻¹ per frequency.

    Parameters
    ----------
    L : ndarray of complex, shape (n, n, n_f) or (n_f,)
        A loop gain matrix, or a scalar loop.

    Returns
    -------
    ndarray of complex, shape (n, n, n_f)
        S; (1, 1, n_f) for a scalar loop.
    """
    L = np.asarray(L)
    if L.ndim == 1:
        return (1.0 / (1.0 + L))[None, None, :]
    eye = np.eye(L.shape[0])
    return np.moveaxis(np.linalg.inv(eye[None] + np.moveaxis(L, 2, 0)), 0, 2)


def loop_at_a_time(L: np.ndarray) -> np.ndarray:
    """L_i = 1/S_ii − 1 for each channel: one loop broken, the others closed.

    Parameters
    ----------
    L : ndarray of complex, shape (n, n, n_f)
        The loop gain matrix.

    Returns
    -------
    ndarray of complex, shape (n, n_f)
        Each channel's loop gain.

    Examples
    --------
    Decoupled loops are their own diagonal:

    >>> import numpy as np
    >>> L = np.zeros((2, 2, 1), complex)
    >>> L[0, 0], L[1, 1] = 1.0, 3.0
    >>> loop_at_a_time(L).real.tolist()
    [[1.0], [3.0]]
    """
    S = sensitivity(L)
    return 1.0 / np.einsum("iif->if", S) - 1.0


def loop_report(f, L) -> dict:
    """Margins of a scalar loop (`crossover_margins`) and its `sensitivity_peak`.

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Frequencies (Hz), ascending.
    L : ndarray of complex, shape (n_f,)
        The loop gain.

    Returns
    -------
    dict
        The entries of both.
    """
    return {**crossover_margins(f, L), **sensitivity_peak(f, L)}


def sensitivity_peak(f, L) -> dict:
    """M_s = max |1/(1 + L)| of a scalar loop, where, and the margins it guarantees.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequencies (Hz).
    L : ndarray of complex, shape (n_f,)
        The loop gain.

    Returns
    -------
    dict
        "sensitivity_peak" M_s (-) and "sensitivity_peak_hz"; for M_s > 1 also
        "guaranteed_gain_margin_dB" = 20 log10(M_s/(M_s − 1)) and
        "guaranteed_phase_margin_deg" = 2·asin(1/(2M_s)).

    Examples
    --------
    For L = 2/(jω + 1)³ the guaranteed margins lie below the actual 12.04 dB and 67.6°
    (`railride.control.tilt_margins.crossover_margins`):

    >>> import numpy as np
    >>> f = np.geomspace(1e-3, 10.0, 20001)
    >>> peak = sensitivity_peak(f, 2.0 / (2j * np.pi * f + 1) ** 3)
    >>> {k: round(v, 3) for k, v in peak.items()}
    {'sensitivity_peak': 1.667, 'sensitivity_peak_hz': 0.195, 'guaranteed_gain_margin_dB': 7.959, 'guaranteed_phase_margin_deg': 34.915}
    """
    S = np.abs(sensitivity(L)[0, 0])
    i = int(np.argmax(S))
    return _guaranteed(float(S[i]), float(np.asarray(f, dtype=float)[i]))


def _guaranteed(ms: float, at: float) -> dict:
    out = {"sensitivity_peak": ms, "sensitivity_peak_hz": at}
    if ms > 1.0:
        out["guaranteed_gain_margin_dB"] = 20 * math.log10(ms / (ms - 1.0))
        out["guaranteed_phase_margin_deg"] = math.degrees(2 * math.asin(min(1.0, 1 / (2 * ms))))
    return out


def active_curves(
    d, commands, form: LinearForm, names, f=None
) -> tuple[np.ndarray, dict, np.ndarray]:
    """What the active suspension's Bode and Nyquist diagrams draw
    (`railride.analysis.plots.loop`).

    Parameters
    ----------
    d : DiscreteModel
        The discrete plant.
    commands : ndarray of int, shape (n_u,)
        Its command columns (actuator forces).
    form : LinearForm
        The controller, reading all of ``d``'s output rows (`ActiveSuspension.linear`).
    names : sequence of str
        The actuators, in the order of ``commands``.
    f : array_like, shape (n_f,), optional
        Frequencies (Hz); `frequencies` of ``d.dt`` if omitted.

    Returns
    -------
    f : ndarray, shape (n_f,)
        Frequencies (Hz).
    loops : dict of str to ndarray of complex, shape (n_f,)
        Per actuator its loop-at-a-time L_i(f).
    sigma : ndarray, shape (n_f,)
        Largest singular value of S(f).
    """
    f = frequencies(d.dt) if f is None else np.asarray(f, dtype=float)
    L = active_loop(d, commands, form, f)
    sigma = np.linalg.svd(np.moveaxis(sensitivity(L), 2, 0), compute_uv=False)[:, 0]
    return f, dict(zip(names, loop_at_a_time(L), strict=True)), sigma


def active_report(d, commands, form: LinearForm, names, f=None) -> dict:
    """Margins of the active suspension, loop at a time (phase margins as
    `crossover_margins` gives them: the angle from L to −1 at the gain crossover).

    Parameters
    ----------
    d : DiscreteModel
        The discrete plant.
    commands : ndarray of int, shape (n_u,)
        Its command columns (actuator forces).
    form : LinearForm
        The controller, reading all of ``d``'s output rows (`ActiveSuspension.linear`).
    names : sequence of str
        The actuators, in the order of ``commands``.
    f : array_like, shape (n_f,), optional
        Frequencies (Hz); `frequencies` of ``d.dt`` if omitted.

    Returns
    -------
    dict
        "stable" (from the closed loop's eigenvalues, `loop_stability`), "channels": per
        actuator its `loop_report` and "stable", and "input_sensitivity": the peak of
        σ_max(S) over all channels with the margins it guarantees.
    """
    f, loops, sigma = active_curves(d, commands, form, names, f)
    i = int(np.argmax(sigma))
    stable = loop_stability(d, commands, form).stable
    channels = {name: {**loop_report(f, Li), "stable": stable} for name, Li in loops.items()}
    return {
        "stable": stable,
        "channels": channels,
        "input_sensitivity": _guaranteed(float(sigma[i]), float(f[i])),
    }
