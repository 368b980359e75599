"""Tangential contact: Kalker's linear theory (saturated), FASTSIM and Polach's method.

Creepages ξ (longitudinal), η (lateral), spin φ (1/m) of the wheel over the rail; forces on
the wheel (N), opposite to the creepage: in the linear limit all three methods give

    Fx = −G a b C11 ξ,    Fy = −G a b (C22 η + √(ab) C23 φ).

The kernels are compiled (numba) and take arrays, one contact per element.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources

import numpy as np
import numpy.typing as npt

from railride.jit import njit

_T = tomllib.loads(resources.files("railride.contact").joinpath("data", "kalker.toml").read_text())
# one abscissa for both halves of the table: q = a/b for a <= b, q = 2 − b/a for a > b
_Q = np.concatenate([_T["a_over_b"], 2.0 - np.array(_T["b_over_a"][1:])])
_C = np.concatenate([_T["rows_a_le_b"], _T["rows_a_gt_b"][1:]]).reshape(-1, 3, 3)  # [row, Cij, ν]
_NU = np.array(_T["nu"])


@dataclass(frozen=True)
class Polach:
    """Polach (2005) parameters; falling friction μ = μ0((1 − A) e^(−B w) + A), w slip velocity.

    Attributes
    ----------
    kA, kS : float
        Reduction factors of Kalker's coefficient in the areas of adhesion and slip.
    mu0 : float
        Static friction coefficient μ0.
    A, B : float
        Limit friction at infinite slip velocity over μ0; the rate of its fall (s/m).
    """

    kA: float
    kS: float
    mu0: float
    A: float
    B: float


# Polach 2005 (Wear 258, 992–1000), Table 2, as recalled: UNVERIFIED (paper not available here).
POLACH_DRY = Polach(kA=1.00, kS=0.40, mu0=0.55, A=0.40, B=0.60)
POLACH_WET = Polach(kA=0.30, kS=0.10, mu0=0.30, A=0.40, B=0.20)


def kalker_coefficients(
    a_over_b: npt.ArrayLike, nu: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Kalker's creepage coefficients, linear in his table.

    Parameters
    ----------
    a_over_b : array_like
        Semi-axis ratios a/b of the contact ellipse (a along the rolling direction).
    nu : float
        Poisson's ratio, in [0, 0.5].

    Returns
    -------
    C11, C22, C23 : ndarray
        Longitudinal, lateral and spin coefficients (dimensionless), the shape of
        ``a_over_b``.

    Examples
    --------
    Kalker's table at a/b = 1, ν = 0.25:

    >>> [round(float(c), 2) for c in kalker_coefficients(1.0, 0.25)]
    [4.12, 3.67, 1.47]
    """
    g = np.asarray(a_over_b, dtype=float)
    out = np.empty((3,) + g.shape)
    _coefficients(g.ravel(), float(nu), _Q, _C, _NU, out.reshape(3, -1))
    return out[0], out[1], out[2]


@njit(cache=True)
def _coeff(
    g: float, nu: float, Q: np.ndarray, C: np.ndarray, NU: np.ndarray, out3: np.ndarray
) -> None:
    """C11, C22, C23 at a/b = ``g`` and ``nu`` into ``out3``: bilinear in Kalker's table."""
    q = g if g <= 1.0 else 2.0 - 1.0 / g
    q = min(max(q, Q[0]), Q[-1])
    i = min(int((q - Q[0]) / (Q[1] - Q[0])), Q.size - 2)  # the rows are 0.1 apart in q
    t = (q - Q[i]) / (Q[i + 1] - Q[i])
    j = 0 if nu <= NU[1] else 1
    u = (nu - NU[j]) / (NU[j + 1] - NU[j])
    for c in range(3):
        lo = C[i, c, j] * (1 - u) + C[i, c, j + 1] * u
        hi = C[i + 1, c, j] * (1 - u) + C[i + 1, c, j + 1] * u
        out3[c] = lo * (1 - t) + hi * t


@njit(cache=True)
def _coefficients(
    g: np.ndarray, nu: float, Q: np.ndarray, C: np.ndarray, NU: np.ndarray, out: np.ndarray
) -> None:
    c3 = np.empty(3)
    for k in range(g.size):
        _coeff(g[k], nu, Q, C, NU, c3)
        out[0, k], out[1, k], out[2, k] = c3[0], c3[1], c3[2]


def kalker_linear(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    N: npt.ArrayLike,
    mu: npt.ArrayLike,
    G: float,
    nu: float,
    xi: npt.ArrayLike,
    eta: npt.ArrayLike,
    phi: npt.ArrayLike,
    saturate: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Creep forces by Kalker's linear theory, saturated towards μN unless told not to.

    Fx = −G a b C11 ξ, Fy = −G a b (C22 η + √(ab) C23 φ); the saturation is the
    Johnson–Vermeulen cubic F = μN(u − u²/3 + u³/27) for u = |F_lin|/μN < 3, μN beyond.

    Parameters
    ----------
    a, b : array_like
        Semi-axes of the contact ellipse (m), a along the rolling direction.
    N : array_like
        Normal force (N).
    mu : array_like
        Friction coefficient.
    G : float
        Shear modulus (Pa).
    nu : float
        Poisson's ratio.
    xi, eta : array_like
        Longitudinal and lateral creepages (dimensionless).
    phi : array_like
        Spin creepage (1/m).
    saturate : bool, default True
        Apply the Johnson–Vermeulen saturation.

    Returns
    -------
    Fx, Fy : ndarray
        Longitudinal and lateral creep forces (N), broadcast over the inputs.

    Examples
    --------
    Unsaturated, pure longitudinal creepage: Fx = −G a b C11 ξ.

    >>> G, a, xi = 8e10, 0.006, 1e-5
    >>> Fx, Fy = kalker_linear(a, a, 1e5, 0.3, G, 0.28, xi, 0.0, 0.0, saturate=False)
    >>> c11 = kalker_coefficients(1.0, 0.28)[0]
    >>> bool(abs(Fx - (-G * a * a * c11 * xi)) < 1e-9), abs(float(Fy))
    (True, 0.0)
    """
    args = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (a, b, N, mu, xi, eta, phi)))
    Fx, Fy = np.empty(args[0].shape), np.empty(args[0].shape)
    a_, b_, N_, mu_, xi_, eta_, phi_ = (v.ravel() for v in args)
    _linear(
        a_,
        b_,
        N_,
        mu_,
        xi_,
        eta_,
        phi_,
        float(G),
        float(nu),
        bool(saturate),
        _Q,
        _C,
        _NU,
        Fx.ravel(),
        Fy.ravel(),
    )
    return Fx, Fy


@njit(cache=True, fastmath=True)
def _linear(
    a: np.ndarray,
    b: np.ndarray,
    N: np.ndarray,
    mu: np.ndarray,
    xi: np.ndarray,
    eta: np.ndarray,
    phi: np.ndarray,
    G: float,
    nu: float,
    saturate: bool,
    Q: np.ndarray,
    C: np.ndarray,
    NU: np.ndarray,
    Fx: np.ndarray,
    Fy: np.ndarray,
) -> None:
    c3 = np.empty(3)
    for k in range(a.size):
        _coeff(a[k] / b[k], nu, Q, C, NU, c3)
        ab = a[k] * b[k]
        fx = -G * ab * c3[0] * xi[k]
        fy = -G * ab * (c3[1] * eta[k] + np.sqrt(ab) * c3[2] * phi[k])
        if saturate:
            scale = johnson_vermeulen(np.hypot(fx, fy), mu[k] * N[k])
            fx, fy = fx * scale, fy * scale
        Fx[k], Fy[k] = fx, fy


@njit(cache=True, fastmath=True)
def johnson_vermeulen(force: float, cap: float) -> float:
    """Factor that saturates a linear creep force towards μN (Shen–Hedrick–Elkins):
    F = μN(u − u²/3 + u³/27) for u = force/μN < 3, μN beyond.

    Parameters
    ----------
    force : float
        The linear creep force's magnitude (N, ≥ 0).
    cap : float
        μN (N).

    Returns
    -------
    float
        The factor F / force (dimensionless): 1 for no force, 0 without friction.

    Examples
    --------
    At u = 3 the force reaches μN:

    >>> johnson_vermeulen(3.0, 1.0) * 3.0
    1.0
    """
    if force <= 0.0:
        return 1.0
    if cap <= 0.0:
        return 0.0
    u = force / cap
    return (1.0 - u / 3.0 + u * u / 27.0) if u < 3.0 else 1.0 / u


def fastsim(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    N: npt.ArrayLike,
    mu: npt.ArrayLike,
    G: float,
    nu: float,
    xi: npt.ArrayLike,
    eta: npt.ArrayLike,
    phi: npt.ArrayLike,
    nx: int = 10,
    ny: int = 10,
) -> tuple[np.ndarray, np.ndarray]:
    """Creep forces by Kalker's FASTSIM on nx × ny elements, parabolic pressure
    ∝ (1 − x²/a² − y²/b²) scaled so that the elements carry N (so full slip gives μN
    exactly).

    Parameters
    ----------
    a, b : array_like
        Semi-axes of the contact ellipse (m), a along the rolling direction.
    N : array_like
        Normal force (N).
    mu : array_like
        Friction coefficient.
    G : float
        Shear modulus (Pa).
    nu : float
        Poisson's ratio.
    xi, eta : array_like
        Longitudinal and lateral creepages (dimensionless).
    phi : array_like
        Spin creepage (1/m).
    nx, ny : int, default 10
        Elements along and across the rolling direction.

    Returns
    -------
    Fx, Fy : ndarray
        Longitudinal and lateral creep forces on the wheel (N), broadcast over the inputs.

    Examples
    --------
    Full slip: the force is μN, against the creepage.

    >>> Fx, Fy = fastsim(0.006, 0.006, 1e5, 0.3, 8e10, 0.28, 0.1, 0.0, 0.0)
    >>> round(float(Fx)), abs(float(Fy)) < 1e-9
    (-30000, True)
    """
    args = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (a, b, N, mu, xi, eta, phi)))
    Fx, Fy = np.empty(args[0].shape), np.empty(args[0].shape)
    a_, b_, N_, mu_, xi_, eta_, phi_ = (v.ravel() for v in args)
    _fastsim(
        a_,
        b_,
        N_,
        mu_,
        xi_,
        eta_,
        phi_,
        float(G),
        float(nu),
        nx,
        ny,
        _Q,
        _C,
        _NU,
        Fx.ravel(),
        Fy.ravel(),
    )
    return Fx, Fy


@njit(cache=True, fastmath=True)
def _fastsim(
    a: np.ndarray,
    b: np.ndarray,
    N: np.ndarray,
    mu: np.ndarray,
    xi: np.ndarray,
    eta: np.ndarray,
    phi: np.ndarray,
    G: float,
    nu: float,
    nx: int,
    ny: int,
    Q: np.ndarray,
    C: np.ndarray,
    NU: np.ndarray,
    Fx: np.ndarray,
    Fy: np.ndarray,
) -> None:
    c3 = np.empty(3)
    for k in range(a.size):
        A, Bk = a[k], b[k]
        _coeff(A / Bk, nu, Q, C, NU, c3)
        sx = xi[k] * 3.0 * G * c3[0] / (8.0 * A)  # ξ/L1, L1 = 8a/(3 G C11)
        sy = eta[k] * 3.0 * G * c3[1] / (8.0 * A)  # η/L2
        sp = (
            phi[k] * 4.0 * G * c3[2] / (np.pi * A * np.sqrt(A / Bk))
        )  # φ/L3, L3 = πa√(a/b)/(4 G C23)
        dy = 2.0 * Bk / ny
        area = 0.0  # ∑ (1 − x²/a² − y²/b²) dx dy on the elements
        for j in range(ny):
            ry = 1.0 - ((-Bk + (j + 0.5) * dy) / Bk) ** 2
            dx = 2.0 * A * np.sqrt(ry) / nx
            for i in range(nx):
                area += (ry - ((A * np.sqrt(ry) - (i + 0.5) * dx) / A) ** 2) * dx * dy
        pmax = mu[k] * N[k] / area  # μ × peak pressure, the elements carrying N
        fx = fy = 0.0
        for j in range(ny):
            y = -Bk + (j + 0.5) * dy
            ry = 1.0 - (y / Bk) ** 2
            aj = A * np.sqrt(ry)
            dx = 2.0 * aj / nx
            gx = sx - sp * y
            px = py = sx_sum = sy_sum = 0.0
            for i in range(nx):  # element centres, leading edge first
                x = aj - (i + 0.5) * dx
                h = 0.5 * dx if i == 0 else dx
                px -= h * gx
                py -= h * (sy + sp * (x + 0.5 * h))
                bound = pmax * max(ry - (x / A) ** 2, 0.0)
                q2 = px * px + py * py
                if q2 > bound * bound:
                    scale = bound / np.sqrt(q2)
                    px *= scale
                    py *= scale
                sx_sum += px
                sy_sum += py
            fx += sx_sum * dx * dy
            fy += sy_sum * dx * dy
        Fx[k], Fy[k] = fx, fy


def polach(
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    N: npt.ArrayLike,
    G: float,
    nu: float,
    xi: npt.ArrayLike,
    eta: npt.ArrayLike,
    phi: npt.ArrayLike,
    speed: npt.ArrayLike,
    params: Polach = POLACH_DRY,
) -> tuple[np.ndarray, np.ndarray]:
    """Creep forces by Polach's method (2005) with falling friction at the slip velocity
    speed·|s|. Spin enters as its Kalker-linear equivalent lateral creepage
    √(ab) C23/C22 φ (reconstructed: Polach's separate spin force is not implemented).

    Parameters
    ----------
    a, b : array_like
        Semi-axes of the contact ellipse (m), a along the rolling direction.
    N : array_like
        Normal force (N).
    G : float
        Shear modulus (Pa).
    nu : float
        Poisson's ratio.
    xi, eta : array_like
        Longitudinal and lateral creepages (dimensionless).
    phi : array_like
        Spin creepage (1/m).
    speed : array_like
        Rolling speed (m/s).
    params : Polach, default POLACH_DRY
        Reduction factors and friction law.

    Returns
    -------
    Fx, Fy : ndarray
        Longitudinal and lateral creep forces on the wheel (N), broadcast over the inputs.

    Examples
    --------
    No creepage, no force; large creepage at rest (no falling friction yet) tends to μ0·N:

    >>> [float(f) for f in polach(0.006, 0.006, 1e5, 8e10, 0.28, 0.0, 0.0, 0.0, 30.0)]
    [0.0, 0.0]
    >>> Fx, _ = polach(0.006, 0.006, 1e5, 8e10, 0.28, 100.0, 0.0, 0.0, 0.0)
    >>> bool(abs(Fx / (-0.55 * 1e5) - 1.0) < 1e-3)
    True
    """
    args = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (a, b, N, xi, eta, phi, speed))
    )
    Fx, Fy = np.empty(args[0].shape), np.empty(args[0].shape)
    p = params
    a_, b_, N_, xi_, eta_, phi_, speed_ = (v.ravel() for v in args)
    _polach(
        a_,
        b_,
        N_,
        xi_,
        eta_,
        phi_,
        speed_,
        float(G),
        float(nu),
        p.kA,
        p.kS,
        p.mu0,
        p.A,
        p.B,
        _Q,
        _C,
        _NU,
        Fx.ravel(),
        Fy.ravel(),
    )
    return Fx, Fy


@njit(cache=True, fastmath=True)
def _polach(
    a: np.ndarray,
    b: np.ndarray,
    N: np.ndarray,
    xi: np.ndarray,
    eta: np.ndarray,
    phi: np.ndarray,
    speed: np.ndarray,
    G: float,
    nu: float,
    kA: float,
    kS: float,
    mu0: float,
    Af: float,
    Bf: float,
    Q: np.ndarray,
    C: np.ndarray,
    NU: np.ndarray,
    Fx: np.ndarray,
    Fy: np.ndarray,
) -> None:
    c3 = np.empty(3)
    for k in range(a.size):
        _coeff(a[k] / b[k], nu, Q, C, NU, c3)
        sx = xi[k]
        sy = eta[k] + np.sqrt(a[k] * b[k]) * c3[2] / c3[1] * phi[k]
        s = np.hypot(sx, sy)
        if s == 0.0:
            Fx[k], Fy[k] = 0.0, 0.0
            continue
        mu = mu0 * ((1.0 - Af) * np.exp(-Bf * speed[k] * s) + Af)
        Cg = 3.0 / 8.0 * G / a[k] * np.hypot(c3[0] * sx, c3[1] * sy) / s
        eps = 2.0 / 3.0 * Cg * np.pi * a[k] ** 2 * b[k] * s / (N[k] * mu)
        F = 2.0 * N[k] * mu / np.pi * (kA * eps / (1.0 + (kA * eps) ** 2) + np.arctan(kS * eps))
        Fx[k], Fy[k] = -F * sx / s, -F * sy / s
