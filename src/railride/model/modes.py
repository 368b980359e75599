"""Modal analysis of an assembled model: frequencies, damping ratios, readable labels."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from railride.model.assembly import LinearModel

SHARE_FOR_COMBINED_LABEL = 0.5  # a second body enters the label above this share of the first
COUPLED_SHARE = 0.25  # another coordinate of the same body enters the label above this share


@dataclass(frozen=True)
class Mode:
    """One mode: undamped natural frequency ωn/2π (Hz), damped frequency Im λ/2π (Hz; 0 when
    overdamped), damping ratio ζ (> 1 when overdamped), a label and the DOFs that carry its
    energy (shares sum to 1).

    An oscillatory mode is one complex pair λ, λ̄: ωn = |λ|, ζ = −Re λ/|λ|. An overdamped
    mode is two real roots λ1, λ2 of one shape: (s − λ1)(s − λ2) = s² + 2ζωn s + ωn², so
    ωn = √(λ1 λ2) and ζ = −(λ1 + λ2)/(2ωn). ``eigenvalue`` is the slowest root (largest
    real part), ``roots`` all roots of the mode (one of a complex pair).

    Attributes
    ----------
    frequency_hz : float
        Undamped natural frequency ωn/2π (Hz).
    damped_frequency_hz : float
        Im λ/2π (Hz); 0 when overdamped.
    damping_ratio : float
        ζ (> 1 when overdamped).
    label : str
        Readable name ("car body bounce", "front bogie + rear bogie pitch (anti-phase)").
    participation : tuple of (str, float)
        The coordinates that carry the mode's energy and their shares (sum 1).
    eigenvalue : complex
        The slowest root (1/s).
    overdamped : bool
        Two real roots of one shape.
    roots : tuple of complex
        All roots of the mode (1/s; one of a complex pair).
    """

    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    label: str
    participation: tuple[tuple[str, float], ...]
    eigenvalue: complex
    overdamped: bool = False
    roots: tuple[complex, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        """The mode as a JSON-ready dict.

        Returns
        -------
        dict
            The attributes by name; complex numbers as [real, imag] pairs, participation
            as {"dof", "share"} records.
        """
        d = asdict(self)
        d["eigenvalue"] = [self.eigenvalue.real, self.eigenvalue.imag]
        d["roots"] = [[r.real, r.imag] for r in self.roots]
        d["participation"] = [{"dof": k, "share": v} for k, v in self.participation]
        return d


def first_order_matrix(model: LinearModel) -> np.ndarray:
    """The system matrix of the free vehicle.

    Parameters
    ----------
    model : LinearModel
        The assembled model.

    Returns
    -------
    ndarray, shape (2·ndof, 2·ndof)
        A of ẋ = A x for x = [q, q̇] with no inputs: [[0, I], [−M⁻¹K, −M⁻¹C]].
    """
    n = model.ndof
    Minv = np.diag(1.0 / np.diag(model.M))
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ model.K, -Minv @ model.C]])


def modes(model: LinearModel) -> list[Mode]:
    """All modes of a model, sorted by undamped natural frequency.

    One mode per complex pair of eigenvalues, one per pair of real roots of the same shape
    (overdamped), and any real root left unpaired on its own.

    Parameters
    ----------
    model : LinearModel
        The assembled model.

    Returns
    -------
    list of Mode
        Frequency (Hz), damping ratio, label and participation of each mode.

    Examples
    --------
    The mass-on-spring: fn = √(k/m)/2π = 5.033 Hz, ζ = c/(2√(k m)) = 0.0316.

    >>> from railride.model.description import (
    ...     Body, BodyPoint, InputPoint, ModelDescription, SpringDamper)
    >>> from railride.model.assembly import assemble
    >>> body = Body("mass", "mass", 1000.0, (1.0, 1.0, 1.0), (0.0, 0.0, 0.5), ("z",))
    >>> spring = SpringDamper("spring", "primary", InputPoint("rail", 0.0, "left"),
    ...                       BodyPoint("mass", (0.0, 0.0, 0.0)), (0.0, 0.0, 1.0), 1e6, 2e3)
    >>> model = assemble(ModelDescription("mass-on-spring", (body,), (spring,)))
    >>> mode = modes(model)[0]
    >>> round(mode.frequency_hz, 3), round(mode.damping_ratio, 4), mode.label
    (5.033, 0.0316, 'mass bounce')
    """
    lam, vec = np.linalg.eig(first_order_matrix(model))
    n = model.ndof
    mass = np.diag(model.M)
    result = [
        _mode(model, vec[:n, i], mass, (complex(lam[i]),)) for i in np.flatnonzero(lam.imag > 0.0)
    ]
    for group in _pair_real_roots(lam, vec[:n], mass):
        shape = vec[:n, group[np.argmax(lam.real[group])]]
        result.append(_mode(model, shape, mass, tuple(complex(lam[i]) for i in group)))
    return sorted(result, key=lambda m: m.frequency_hz)


def _pair_real_roots(lam: np.ndarray, shapes: np.ndarray, mass: np.ndarray) -> list[np.ndarray]:
    """Real roots grouped by shape: the two most alike (mass-weighted |cos|) first, greedily."""
    real = [int(i) for i in np.flatnonzero(lam.imag == 0.0)]
    unit = {i: shapes[:, i] / np.sqrt(np.sum(mass * np.abs(shapes[:, i]) ** 2)) for i in real}
    alike = sorted(
        (
            (abs(np.sum(mass * unit[i] * unit[j])), i, j)
            for a, i in enumerate(real)
            for j in real[a + 1 :]
        ),
        reverse=True,
    )
    left = set(real)
    groups: list[np.ndarray] = []
    for distinct in (True, False):  # a repeated root (symmetric bogies) pairs with another
        for _, i, j in alike:  # value first, with its own double only if nothing else
            if (
                i in left
                and j in left
                and np.sign(lam[i].real) == np.sign(lam[j].real)
                and (not distinct or not np.isclose(lam[i].real, lam[j].real, rtol=1e-6))
            ):
                groups.append(np.array([i, j]))
                left -= {i, j}
    return groups + [np.array([i]) for i in sorted(left)]


def _mode(
    model: LinearModel, shape: np.ndarray, mass: np.ndarray, roots: tuple[complex, ...]
) -> Mode:
    """The mode of one shape and its roots (a complex pair's one, or one or two real roots)."""
    energy = np.abs(shape) ** 2 * mass
    share = energy / energy.sum()
    order = np.argsort(share)[::-1]
    participation = tuple((model.dof_labels[j], float(share[j])) for j in order[:4])
    label = _label(model, shape, share, order)
    if len(roots) == 2:  # two real roots: s² + 2ζωn s + ωn²
        wn = float(np.sqrt(roots[0].real * roots[1].real))
        zeta = -(roots[0].real + roots[1].real) / (2 * wn)
        label += " (overdamped)"
    elif roots[0].imag == 0.0:  # a real root with no partner: a first-order motion
        wn, zeta = abs(roots[0].real), 1.0
        label += " (real root, first order)"
    else:
        wn = abs(roots[0])
        zeta = -roots[0].real / wn if wn > 0 else 1.0
    slowest = max(roots, key=lambda r: r.real)
    return Mode(
        wn / (2 * np.pi),
        slowest.imag / (2 * np.pi),
        float(zeta),
        label,
        participation,
        slowest,
        len(roots) == 2,
        roots,
    )


def _label(model: LinearModel, shape: np.ndarray, share: np.ndarray, order: np.ndarray) -> str:
    """A readable name from the coordinates that carry the energy (``order``: by share)."""
    first = order[0]
    word = model.dofs[first].split(".")[1]
    partners = [
        j
        for j in order[1:]
        if model.dofs[j].split(".")[1] == word
        and share[j] >= SHARE_FOR_COMBINED_LABEL * share[first]
    ]
    if not partners:
        body = model.dofs[first].split(".")[0]
        coupled = [
            j
            for j in order[1:]
            if model.dofs[j].split(".")[0] == body and share[j] >= COUPLED_SHARE
        ]
        if coupled:
            dofs = {model.dofs[j].split(".")[1]: j for j in (first, *coupled)}
            if set(dofs) == {"y", "roll"}:  # sway: the roll centre below or above the CG
                below = (shape[dofs["y"]] * np.conj(shape[dofs["roll"]])).real < 0
                label = model.dof_labels[first].rsplit(" ", 1)[0]
                return f"{label} {'lower' if below else 'upper'} sway (lateral + roll)"
            words = [model.dof_labels[j].rsplit(" ", 1)[1] for j in coupled]
            return " + ".join([model.dof_labels[first], *words])
        return model.dof_labels[first]
    bodies = [model.dof_labels[j].rsplit(" ", 1)[0] for j in (first, *partners)]
    text = " + ".join(sorted(bodies)) + " " + model.dof_labels[first].rsplit(" ", 1)[1]
    if len(partners) == 1:
        same = (shape[first] * np.conj(shape[partners[0]])).real > 0
        text += " (in phase)" if same else " (anti-phase)"
    return text
