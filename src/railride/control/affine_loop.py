"""The active-suspension loop compiled: a linear controller with its own output limit and
anti-windup, the actuators' limits and the exact plant, one step after another in one
numba loop — the arithmetic of `ActiveSuspension.step` on a controller with an
`AffineLaw`, without a Python call per step.

Per step k, with m the measurements (y[k−1] of the rows read, plus sensor noise), m_c its
first n_c entries (what the controller reads) and s the rest (actuator strokes):

    c[0] = P0 m_c[0]                                  (e.g. a PID's previous error)
    u = Cc c + Dc m_c,   u_l = clip(u, ±limit)
    c ← Ac c + Bc m_c + Ec (u_l − u)                  (anti-windup through Ec)
    demand = u_l or u (what the controller's ``step`` returns, ``returns_limited``)
    applied = clip(cut(demand, s), ±F)                (`railride.control.actuator`)
    ξ ← Φ ξ + Γ u_k,   y_read = C_read ξ + D_read u_k   (u_k: the track inputs and ``applied``)

The plant's states are kept for every step; all outputs come afterwards from one product.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railride.control.linear import LinearForm
from railride.engine.blas import single_thread
from railride.jit import njit


@dataclass(frozen=True)
class AffineLaw:
    """A controller that is linear but for the clip of its output (module docstring).

    Attributes
    ----------
    form : LinearForm
        c' = Ac c + Bc m, u = Cc c + Dc m, on the n_c measurements it reads.
    Ec : ndarray, shape (n_s, n_u)
        Anti-windup gain on u_l − u into the controller state.
    P0 : ndarray, shape (n_s, n_c)
        Initial state c[0] = P0 m[0] (e.g. a PID's previous error).
    limit : float
        Output limit (±, command units: N); inf for none.
    returns_limited : bool
        Whether the controller's ``step`` returns the clipped output u_l (else u).
    """

    form: LinearForm
    Ec: np.ndarray
    P0: np.ndarray
    limit: float
    returns_limited: bool


def run_affine(
    discrete,
    law: AffineLaw,
    u: np.ndarray,
    measured: np.ndarray,
    commanded: np.ndarray,
    xi0: np.ndarray,
    noise: np.ndarray,
    stroke_limit: float,
    force_limit: float,
):
    """The compiled loop (module docstring) over a whole record.

    Parameters
    ----------
    discrete : DiscreteModel
        The exact discrete plant.
    law : AffineLaw
        The controller.
    u : ndarray, shape (n_inputs, n_t)
        The plant's inputs: the track's given, the ``commanded`` columns written in place
        with the applied forces (N).
    measured : ndarray of int, shape (n_c + n_commands,)
        Output rows the loop reads: the controller's n_c, then the actuator strokes (m).
    commanded : ndarray of int, shape (n_commands,)
        The input columns of the actuator forces.
    xi0 : ndarray, shape (n_states,)
        Initial shifted state ξ[0].
    noise : ndarray, shape (n_t, n_c + n_commands)
        Sensor noise added to the readings, in their units.
    stroke_limit : float
        Actuator end of travel (m, ±).
    force_limit : float
        Actuator force limit (N).

    Returns
    -------
    outputs : ndarray, shape (n_outputs, n_t)
        All the plant's outputs.
    demanded : ndarray, shape (n_t, n_commands)
        What the controller asked for (N).
    saturated, cut : ndarray of bool, shape (n_t, n_commands)
        Where the force limit acted, and where the end-of-stroke cut did.
    """
    with single_thread():
        return _run(discrete, law, u, measured, commanded, xi0, noise, stroke_limit, force_limit)


def _run(discrete, law, u, measured, commanded, xi0, noise, stroke_limit, force_limit):
    f = law.form
    commanded = np.asarray(commanded, dtype=np.int64)
    track = np.setdiff1d(np.arange(u.shape[0]), commanded)
    Cm, Dm = discrete.C[measured], discrete.D[measured]
    # the track's share of the state update and of the readings, for all steps at once
    drive = discrete.Gamma[:, track] @ u[track]
    read = Dm[:, track] @ u[track]
    dense = [
        np.ascontiguousarray(a, dtype=float)
        for a in (
            discrete.Phi.T,
            discrete.Gamma[:, commanded].T,
            Cm.T,
            Dm[:, commanded].T,
            drive.T,
            read.T,
            noise,
            f.Ac,
            f.Bc,
            f.Cc,
            f.Dc,
            law.Ec,
            law.P0,
        )
    ]
    xi, applied, demanded, saturated, cut = _loop(
        *dense,
        np.asarray(xi0, dtype=float),
        f.Dc.shape[1],
        law.limit,
        law.returns_limited,
        stroke_limit,
        force_limit,
    )
    u[commanded] = applied.T
    return discrete.C @ xi.T + discrete.D @ u, demanded, saturated, cut


@njit(cache=True)
def _loop(
    PhiT,
    GcT,
    CmT,
    DcmT,
    drive,
    read,
    noise,
    Ac,
    Bc,
    Cc,
    Dc,
    Ec,
    P0,
    xi0,
    n_c,
    limit,
    returns_limited,
    stroke_limit,
    force_limit,
):
    """Matrices transposed, records time-major, so that every inner loop runs along
    contiguous memory (column updates, which vectorise)."""
    n_t, n = drive.shape
    n_m, n_s, p = read.shape[1], Ac.shape[0], GcT.shape[0]
    xis = np.empty((n_t, n))
    applied = np.empty((n_t, p))
    demanded = np.empty((n_t, p))
    saturated = np.zeros((n_t, p), dtype=np.bool_)
    cut = np.zeros((n_t, p), dtype=np.bool_)
    xi = xi0.copy()
    xi_next = np.empty(n)
    c, c_next = np.zeros(n_s), np.empty(n_s)
    m, y = np.zeros(n_m), np.zeros(n_m)
    raw, held = np.empty(p), np.empty(p)
    for k in range(n_t):
        for i in range(n_m):  # the readings of the previous step (zero before the first)
            m[i] = y[i] + noise[k, i]
        if k == 0:
            for r in range(n_s):
                acc = 0.0
                for i in range(n_c):
                    acc += P0[r, i] * m[i]
                c[r] = acc
        for r in range(p):  # the controller's output, clipped at its own limit
            acc = 0.0
            for i in range(n_s):
                acc += Cc[r, i] * c[i]
            for i in range(n_c):
                acc += Dc[r, i] * m[i]
            raw[r] = acc
            held[r] = min(max(acc, -limit), limit)
        for r in range(n_s):
            acc = 0.0
            for i in range(n_s):
                acc += Ac[r, i] * c[i]
            for i in range(n_c):
                acc += Bc[r, i] * m[i]
            for i in range(p):
                acc += Ec[r, i] * (held[i] - raw[i])
            c_next[r] = acc
        c, c_next = c_next, c
        for r in range(p):  # the actuators: end of stroke, then the force limit
            demand = held[r] if returns_limited else raw[r]
            demanded[k, r] = demand
            stroke = m[n_c + r]
            if (stroke >= stroke_limit and demand > 0.0) or (
                stroke <= -stroke_limit and demand < 0.0
            ):
                demand = 0.0
                cut[k, r] = True
            saturated[k, r] = abs(demand) >= force_limit
            applied[k, r] = min(max(demand, -force_limit), force_limit)
        xis[k] = xi
        y[:] = read[k]  # readings y = C_m ξ + D_m u: the track's part, then the rest
        xi_next[:] = drive[k]
        for i in range(n):
            for r in range(n_m):
                y[r] += CmT[i, r] * xi[i]
            for r in range(n):
                xi_next[r] += PhiT[i, r] * xi[i]
        for i in range(p):
            for r in range(n_m):
                y[r] += DcmT[i, r] * applied[k, i]
            for r in range(n):
                xi_next[r] += GcT[i, r] * applied[k, i]
        xi, xi_next = xi_next, xi
    return xis, applied, demanded, saturated, cut
