"""LQR: full-state feedback minimising the continuous cost

    J = ∫ (yᵀ W y + uᵀ R u) dt,   y = C x + D u  (car body accelerations, strokes, …)

over the exact discrete model. The command u is held over each step, so the cost of one
step is an exact quadratic form in (x[k], u[k]) (Van Loan 1978):

    ∫₀^dt zᵀ Qz z dτ,  z = [x; u],  Qz = [[CᵀWC, CᵀWD], [DᵀWC, DᵀWD + R]]

which has a state–command cross term N_d even where D = 0 (the command acts during the
step). The gain K = (R_d + ΓᵀPΓ)⁻¹(ΓᵀPΦ + N_dᵀ) comes from the discrete Riccati solution P
(`scipy.linalg.solve_discrete_are`, the cross term folded into Φ and Q_d).

What it measures: the full plant state x = [q, q̇, f] one step old (an idealisation — on a
vehicle it needs an estimator). It predicts one step ahead with the model,
x̂[k] = Φ x[k−1] + Γ u[k−1] (track input unknown, taken as zero over the step), and
commands u[k] = −K x̂[k], so the nominal loop has exactly the LQR's eigenvalues.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from railride.control.affine_loop import AffineLaw
from railride.control.linear import LinearForm


@dataclass(frozen=True)
class LQRDesign:
    """An LQR design (`design`).

    Attributes
    ----------
    K : ndarray, shape (m, n)
        State feedback gain, u = −K x (command units per state unit).
    P : ndarray, shape (n, n)
        Solution of the discrete Riccati equation.
    Q, R, N : ndarray, shapes (n, n), (m, m), (n, m)
        The sampled weights Q_d, R_d, N_d (`sampled_cost`).
    eigenvalues : ndarray of complex, shape (n,)
        Eigenvalues of Φ − Γ K, the nominal closed loop.
    """

    K: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    N: np.ndarray
    eigenvalues: np.ndarray


def sampled_cost(A, B, Q, R, N, dt) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact weights (Q_d, R_d, N_d) of ``∫₀^dt [x; u]ᵀ [[Q, N], [Nᵀ, R]] [x; u] dτ`` for
    ẋ = A x + B u, u held over the step (Van Loan's block exponential).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        System matrix.
    B : ndarray, shape (n, m)
        Input matrix of the held commands.
    Q : ndarray, shape (n, n)
        State weight of the continuous cost.
    R : ndarray, shape (m, m)
        Command weight.
    N : ndarray, shape (n, m)
        Cross weight.
    dt : float
        Step (s).

    Returns
    -------
    Qd : ndarray, shape (n, n)
        Sampled state weight (symmetric).
    Rd : ndarray, shape (m, m)
        Sampled command weight.
    Nd : ndarray, shape (n, m)
        Sampled cross weight: non-zero even for N = 0, since u acts during the step.

    References
    ----------
    C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE
    Transactions on Automatic Control 23(3), 395–404, 1978.

    Examples
    --------
    ẋ = u: x(τ) = x + u τ, so ∫₀^dt (x + uτ)² + u² dτ has Q_d = dt, N_d = dt²/2 and
    R_d = dt + dt³/3:

    >>> import numpy as np
    >>> one, zero = np.ones((1, 1)), np.zeros((1, 1))
    >>> Qd, Rd, Nd = sampled_cost(zero, one, one, one, zero, 0.1)
    >>> np.round([Qd[0, 0], Rd[0, 0], Nd[0, 0]], 12).tolist()
    [0.1, 0.100333333333, 0.005]
    """
    n, m = B.shape
    F = np.zeros((n + m, n + m))
    F[:n, :n], F[:n, n:] = A, B
    Qz = np.block([[Q, N], [N.T, R]])
    size = n + m
    big = np.zeros((2 * size, 2 * size))
    big[:size, :size], big[:size, size:], big[size:, size:] = -F.T, Qz, F
    E = expm(big * dt)
    W = E[size:, size:].T @ E[:size, size:]
    W = 0.5 * (W + W.T)
    return W[:n, :n], W[n:, n:], W[:n, n:]


def design(A, B, C, D, W, R, dt, Phi=None, Gamma=None) -> LQRDesign:
    """LQR for ẋ = A x + B u with cost weights W on y = C x + D u and R on u, sampled at dt.

    The continuous cost ∫ (yᵀW y + uᵀR u) dt is sampled exactly (`sampled_cost`) and the
    discrete Riccati equation solved for u held over each step.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        System matrix.
    B : ndarray, shape (n, m)
        Input matrix of the commands u.
    C : ndarray, shape (p, n)
        Output matrix of the weighted outputs y.
    D : ndarray, shape (p, m)
        Their feedthrough.
    W : array_like, shape (p, p)
        Output weights (per output unit squared).
    R : array_like, shape (m, m)
        Command weights (per command unit squared).
    dt : float
        Sampling step (s).
    Phi, Gamma : ndarray, optional
        The exact discrete model, if already computed (else from one matrix exponential).

    Returns
    -------
    LQRDesign
        K (u = −K x), P, the discrete weights and the closed-loop eigenvalues.

    Examples
    --------
    The double integrator ẍ = u with y = x, W = R = 1: the continuous optimum is
    K = [1, √2] with poles −(1 ± j)/√2, which the sampled design approaches as dt → 0.

    >>> import numpy as np
    >>> A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    >>> result = design(A, B, np.array([[1.0, 0.0]]), np.zeros((1, 1)), 1.0, 1.0, 1e-3)
    >>> np.round(result.K, 2).tolist()
    [[1.0, 1.41]]
    >>> poles = np.log(result.eigenvalues) / 1e-3
    >>> bool(np.allclose(sorted(poles, key=np.imag), [-(1 + 1j) / 2**0.5, -(1 - 1j) / 2**0.5], atol=1e-3))
    True
    """
    W, R = np.atleast_2d(W), np.atleast_2d(R)
    Qc, Nc, Rc = C.T @ W @ C, C.T @ W @ D, D.T @ W @ D + R
    Qd, Rd, Nd = sampled_cost(A, B, Qc, Rc, Nc, dt)
    if Phi is None:
        n, m = B.shape
        E = expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
        Phi, Gamma = E[:n, :n], E[:n, n:]
    # the cross term folded into Φ and Q_d (the same P): scipy's solver with s = N_d fails to
    # reorder its pencil on plants whose states differ in scale by 1e10 (m against N)
    folded = np.linalg.solve(Rd, Nd.T)
    P = solve_discrete_are(Phi - Gamma @ folded, Gamma, Qd - Nd @ folded, Rd)
    K = np.linalg.solve(Rd + Gamma.T @ P @ Gamma, Gamma.T @ P @ Phi + Nd.T)
    return LQRDesign(K, P, Qd, Rd, Nd, np.linalg.eigvals(Phi - Gamma @ K))


class LQR:
    """Full-state feedback with one-step prediction (module docstring).

    Parameters
    ----------
    design : LQRDesign
        The gain K.
    Phi : ndarray, shape (n, n)
        The plant's exact transition, for the prediction.
    Gamma : ndarray, shape (n, m)
        Its command columns.
    states : sequence of str
        The names of the n plant states it measures (its ``measurements``).
    commands : sequence of str
        The names of the m inputs it sets.
    limit : float, default inf
        The actuators' force limit (N): the prediction uses the clipped previous command.

    Examples
    --------
    >>> import numpy as np
    >>> A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    >>> result = design(A, B, np.array([[1.0, 0.0]]), np.zeros((1, 1)), 1.0, 1.0, 1e-3)
    >>> Phi, Gamma = np.eye(2) + A * 1e-3, B * 1e-3
    >>> lqr = LQR(result, Phi, Gamma, ("x", "v"), ("u",))
    >>> lqr.step(np.zeros(2), 1e-3).tolist()  # at rest: no command
    [0.0]
    """

    def __init__(self, design: LQRDesign, Phi, Gamma, states, commands, limit: float = np.inf):
        self.design, self.Phi, self.Gamma = design, Phi, Gamma
        self.measurements, self.commands = tuple(states), tuple(commands)
        self.limit = float(limit)
        self.reset()

    def reset(self) -> None:
        """The previous command cleared."""
        self._last = np.zeros(len(self.commands))

    def step(self, measured: np.ndarray, dt: float) -> np.ndarray:
        """u[k] = −K x̂[k], x̂[k] = Φ x[k−1] + Γ u[k−1] (module docstring).

        Parameters
        ----------
        measured : ndarray, shape (n_measurements,)
            The measurements of the previous step, in the order of ``measurements``.
        dt : float
            The loop's step (s).

        Returns
        -------
        ndarray, shape (n_commands,)
            Commands (N), unclipped (the actuators clip them).
        """
        predicted = self.Phi @ measured + self.Gamma @ self._last
        u = -self.design.K @ predicted
        self._last = np.clip(u, -self.limit, self.limit)  # what the actuator will apply
        return u

    def linear(self, dt: float) -> LinearForm:
        """c = u[k−1]: c' = u = −KΓ c − KΦ m.

        Parameters
        ----------
        dt : float
            The loop's step (s).

        Returns
        -------
        LinearForm
            The controller without the clip of its previous command.
        """
        KG, KP = self.design.K @ self.Gamma, self.design.K @ self.Phi
        return LinearForm(-KG, -KP, -KG, -KP)

    def affine(self, dt: float) -> AffineLaw:
        """The law for the compiled loop: c = the clipped previous command.

        Parameters
        ----------
        dt : float
            The loop's step (s).

        Returns
        -------
        AffineLaw
            Anti-windup through the identity, output limit the force limit.
        """
        p, m = self.design.K.shape[0], len(self.measurements)
        return AffineLaw(
            self.linear(dt), np.eye(p), np.zeros((p, m)), self.limit, returns_limited=False
        )
