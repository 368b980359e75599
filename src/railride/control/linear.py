"""Linear controllers as discrete state space, and the eigenvalues of the loop they close.

A linear controller (saturation aside) is c[k+1] = Ac c[k] + Bc m[k], u[k] = Cc c[k] + Dc m[k]
with m[k] = y[k−1], the outputs of the previous step (`run_closed_loop`). With the plant
ξ[k+1] = Φ ξ + Γ u, y = C ξ + D u the loop state is [ξ, c, m] and

    ξ' = Φ ξ + Γ Cc c + Γ Dc m
    c' = Ac c + Bc m
    m' = C ξ + D Cc c + D Dc m

Its eigenvalues μ decide stability (|μ| < 1); s = ln(μ)/dt is the matching continuous rate.
An eigenvalue on the unit circle to rounding (|μ| − 1 < MARGINAL) is accepted as marginal:
it is a controller state no measurement sees, e.g. the integrator of the "warp" error
z1 − z2 − z3 + z4 of four sensors on a rigid car body, which is zero whatever it does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MARGINAL = 1e-9  # |μ| up to 1 + this is marginal, not unstable (a growth of 1e-6/s at 1 ms)


@dataclass(frozen=True)
class LinearForm:
    """A linear controller c' = Ac c + Bc m;  u = Cc c + Dc m (one step: c' = c[k+1]).

    Attributes
    ----------
    Ac : ndarray, shape (n_c, n_c)
        Transition of the controller state c (n_c may be 0).
    Bc : ndarray, shape (n_c, n_m)
        Measurements m into the state.
    Cc : ndarray, shape (n_u, n_c)
        State into the commands u.
    Dc : ndarray, shape (n_u, n_m)
        Direct gain from measurements to commands (command units per measured unit).

    Examples
    --------
    >>> form = LinearForm.static([[-2.0]])
    >>> form.Ac.shape, form.Dc.tolist()
    ((0, 0), [[-2.0]])
    """

    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray

    @classmethod
    def static(cls, gain: np.ndarray) -> LinearForm:
        """u = gain · m, no internal state.

        Parameters
        ----------
        gain : array_like, shape (n_u, n_m)
            Command units per measured unit (a scalar or 1-D row is made 2-D).

        Returns
        -------
        LinearForm
            With n_c = 0.
        """
        gain = np.atleast_2d(gain)
        p, m = gain.shape
        return cls(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((p, 0)), gain)

    @classmethod
    def per_channel(cls, Ac, Bc, Cc, Dc, n: int) -> LinearForm:
        """``n`` independent copies of a single-channel controller.

        Parameters
        ----------
        Ac, Bc, Cc, Dc : ndarray
            The single-channel controller's matrices.
        n : int
            Number of channels.

        Returns
        -------
        LinearForm
            Block-diagonal (Kronecker products with the identity).
        """
        eye = np.eye(n)
        return cls(*(np.kron(eye, M) for M in (Ac, Bc, Cc, Dc)))

    def reading(self, selection: np.ndarray) -> LinearForm:
        """The same controller reading m = selection · y.

        Parameters
        ----------
        selection : ndarray, shape (n_m, n_y)
            Picks (or combines) the rows of y the controller reads.

        Returns
        -------
        LinearForm
            Reading y.
        """
        return LinearForm(self.Ac, self.Bc @ selection, self.Cc, self.Dc @ selection)


@dataclass(frozen=True)
class LoopStability:
    """Eigenvalues of the closed loop; the one of largest modulus and its continuous rate.

    Attributes
    ----------
    eigenvalues : ndarray of complex, shape (n_loop,)
        Eigenvalues μ of the loop's transition matrix (`closed_loop`).
    dt : float
        Step (s), for the continuous rate s = ln(μ)/dt.
    marginal, worst, radius, stable
        Properties: how many |μ| = 1 to rounding, the largest other μ, its modulus, and
        whether every |μ| ≤ 1 + `MARGINAL`.

    Examples
    --------
    >>> import numpy as np
    >>> loop = LoopStability(np.array([0.5, 1.0, -0.9 + 0.1j]), 1e-3)
    >>> loop.stable, loop.marginal, loop.worst
    (True, 1, (-0.9+0.1j))
    """

    eigenvalues: np.ndarray
    dt: float

    @property
    def marginal(self) -> int:
        """How many eigenvalues are on the unit circle to rounding."""
        return int(np.sum(np.abs(np.abs(self.eigenvalues) - 1.0) <= MARGINAL))

    @property
    def worst(self) -> complex:
        """The eigenvalue of largest modulus, marginal ones aside (unless all are)."""
        mu = self.eigenvalues
        rest = mu[np.abs(np.abs(mu) - 1.0) > MARGINAL]
        rest = rest if rest.size else mu
        return complex(rest[np.argmax(np.abs(rest))])

    @property
    def radius(self) -> float:
        return float(np.abs(self.worst))

    @property
    def stable(self) -> bool:
        return bool(np.abs(self.eigenvalues).max() <= 1.0 + MARGINAL)

    def describe(self) -> str:
        """The worst eigenvalue μ, its modulus and its continuous rate s = ln(μ)/dt, in words.

        Returns
        -------
        str
            E.g. "eigenvalue μ = … (|μ| = …), s = … 1/s (… Hz)".
        """
        mu = self.worst
        s = np.log(mu) / self.dt
        return (
            f"eigenvalue μ = {mu.real:.6f}{mu.imag:+.6f}j (|μ| = {abs(mu):.6f}), "
            f"s = {s.real:.4g} {'+' if s.imag >= 0 else '−'} {abs(s.imag):.4g}j 1/s "
            f"({abs(s.imag) / (2 * np.pi):.3g} Hz)"
        )


def loop_matrix(Phi, Gamma, C, D, form: LinearForm) -> np.ndarray:
    """The closed-loop transition matrix of the plant (Φ, Γ, C, D) and ``form`` (module doc).

    Parameters
    ----------
    Phi : ndarray, shape (n, n)
        The plant's state transition.
    Gamma : ndarray, shape (n, n_u)
        Its command columns only.
    C : ndarray, shape (n_y, n)
        The output rows the controller reads.
    D : ndarray, shape (n_y, n_u)
        Their feedthrough from the commands.
    form : LinearForm
        The controller, reading those n_y rows (n_m = n_y).

    Returns
    -------
    ndarray, shape (n + n_c + n_y, n + n_c + n_y)
        Transition of the loop state [ξ, c, m].

    Examples
    --------
    ξ' = 0.9 ξ + 0.1 u under u = −2 m, m' = ξ: the loop [[0.9, −0.2], [1, 0]] has
    eigenvalues with μ² − 0.9 μ + 0.2 = 0, μ = 0.4 and 0.5.

    >>> import numpy as np
    >>> M = loop_matrix(np.array([[0.9]]), np.array([[0.1]]), np.array([[1.0]]),
    ...                 np.array([[0.0]]), LinearForm.static([[-2.0]]))
    >>> M.tolist(), sorted(np.linalg.eigvals(M).round(12).tolist())
    ([[0.9, -0.2], [1.0, 0.0]], [0.4, 0.5])
    """
    n, nc = Phi.shape[0], form.Ac.shape[0]
    top = np.hstack([Phi, Gamma @ form.Cc, Gamma @ form.Dc])
    middle = np.hstack([np.zeros((nc, n)), form.Ac, form.Bc])
    bottom = np.hstack([C, D @ form.Cc, D @ form.Dc])
    return np.vstack([top, middle, bottom])


def closed_loop(d, commands: np.ndarray, form: LinearForm) -> np.ndarray:
    """The transition matrix of the discrete plant ``d`` closed by ``form``.

    Parameters
    ----------
    d : DiscreteModel
        The plant.
    commands : ndarray of int, shape (n_u,)
        The input columns the controller sets.
    form : LinearForm
        The controller, reading all of ``d``'s output rows (`LinearForm.reading`); only the
        rows it reads get a memory in the loop.

    Returns
    -------
    ndarray, shape (n_loop, n_loop)
        `loop_matrix` of the loop; its first ``d.n_states`` states are the plant's ξ.
    """
    measured = np.flatnonzero(np.any(form.Bc != 0, axis=0) | np.any(form.Dc != 0, axis=0))
    # only the rows the controller reads need a memory: keep the loop small
    reduced = LinearForm(form.Ac, form.Bc[:, measured], form.Cc, form.Dc[:, measured])
    G = d.Gamma[:, commands]
    return loop_matrix(d.Phi, G, d.C[measured], d.D[measured][:, commands], reduced)


def loop_stability(d, commands: np.ndarray, form: LinearForm) -> LoopStability:
    """Eigenvalues of the discrete plant ``d`` closed by ``form`` (`closed_loop`).

    Parameters
    ----------
    d : DiscreteModel
        The plant.
    commands : ndarray of int, shape (n_u,)
        The input columns the controller sets.
    form : LinearForm
        The controller, reading all of ``d``'s output rows.

    Returns
    -------
    LoopStability
        The loop's eigenvalues at step ``d.dt``.
    """
    return LoopStability(np.linalg.eigvals(closed_loop(d, commands, form)), d.dt)
