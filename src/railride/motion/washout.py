"""Classical washout (Reid & Nahon structure, tilt-and-motion.md §4.1) on the specific force
f (m/s²) and the angular rates ω (rad/s) at the driver's seat, package axes (x forward,
y left, z up; at rest f = (0, 0, +g)).

    f_s  = g·e_z + lim(k_f·(f − g·e_z))                 scaled dynamic part, per axis
    a_I  = R(β)·f_s − g·e_z                             inertial acceleration asked for
    S    = s / ((s² + 2ζω_n s + ω_n²)(s + ω_b)) · a_I  (= ∫∫ third-order high-pass)
    f_LP = ω_t² / (s² + 2ζ_t ω_t s + ω_t²) · f_s      tilt coordination, x and y
    roll_tc = asin(f_LP,y / g),  pitch_tc = −asin(f_LP,x / g),  rate-limited
    β_HP = s / (s² + 2ζω s + ω²) · T_s(β)·k_ω·ω       rotational high-pass on Euler rates

A platform at rest tilted by (roll φ, pitch θ) feels f = Rᵀ·g·e_z = (−g sin θ,
g sin φ cos θ, g cos φ cos θ) [D], hence the tilt signs above: a left-hand curve
(f_y > 0) rolls the platform left side up. The sustained part of f ends in the tilt; the
position high-passes return to neutral. Filters are exact for inputs held over a step
(zero-order hold, matrix exponential, scipy.signal.cont2discrete), all eight channels one
discrete state-space model; the step is compiled (numba, cached on disk), `_step`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
from pydantic import Field
from scipy.linalg import block_diag
from scipy.signal import cont2discrete, tf2ss

from railride.errors import InputError
from railride.files import Strict, read_toml, validate
from railride.motion.platform import GRAVITY
from railride.motion.stewart import rotation

WASHOUTS = Path(__file__).parent / "washout"
E_Z = np.array([0.0, 0.0, 1.0])


class Translational(Strict):
    """[surge], [sway], [heave] of a washout file: one translational channel.

    Attributes
    ----------
    scale : float
        k_f on the dynamic specific force f − g·e_z (-), ≥ 0.
    limit_m_s2 : float
        Limit on the scaled dynamic specific force (m/s²), > 0.
    omega_rad_s : float
        ω_n of the second-order high-pass (rad/s).
    zeta : float
        ζ of the second-order high-pass (-).
    omega_b_rad_s : float
        ω_b of the first-order high-pass that returns the position to neutral (rad/s).
    """

    scale: float = Field(ge=0)
    limit_m_s2: float = Field(gt=0)  # on the scaled dynamic specific force
    omega_rad_s: float  # second-order high-pass corner
    zeta: float
    omega_b_rad_s: float  # first-order high-pass corner (returns the position to neutral)


class Rotational(Strict):
    """[roll], [pitch], [yaw] of a washout file: one rotational high-pass.

    Attributes
    ----------
    scale : float
        k_ω on the angular rate (-), ≥ 0.
    limit_deg_s : float
        Limit on the scaled rate (°/s), > 0.
    omega_rad_s : float
        ω of the second-order high-pass (rad/s).
    zeta : float
        ζ of the second-order high-pass (-).
    """

    scale: float = Field(ge=0)
    limit_deg_s: float = Field(gt=0)
    omega_rad_s: float
    zeta: float


class Tilt(Strict):
    """[tilt] of a washout file: tilt coordination of the sustained x and y specific force.

    Attributes
    ----------
    omega_rad_s : float
        ω_t of the second-order low-pass (rad/s).
    zeta : float
        ζ_t of the low-pass (-).
    rate_limit_deg_s : float
        Rate limit of the tilt angles (°/s), > 0.
    max_deg : float
        Largest tilt angle (°), 0 < · < 90.
    """

    omega_rad_s: float
    zeta: float
    rate_limit_deg_s: float = Field(gt=0)
    max_deg: float = Field(gt=0, lt=90)


class InputChecks(Strict):
    """[input] of a washout file: the limits beyond which a vehicle state is absurd (park).

    Attributes
    ----------
    max_specific_force_m_s2 : float
        Largest |f − g·e_z| accepted (m/s²).
    max_angular_rate_deg_s : float
        Largest |ω| component accepted (°/s).
    """

    max_specific_force_m_s2: float = Field(gt=0)  # |f − g·e_z| above this is absurd: park
    max_angular_rate_deg_s: float = Field(gt=0)


class Safety(Strict):
    """[safety] of a washout file.

    Attributes
    ----------
    stale_timeout_s : float
        No vehicle state for this long washes the platform out to neutral (s).
    jerk_m_s3, jerk_deg_s3 : float
        Jerk limits of the wash-out, engage and park trajectories (m/s³, °/s³).
    """

    stale_timeout_s: float = Field(gt=0)
    jerk_m_s3: float = Field(gt=0)  # wash-out, engage and park trajectories
    jerk_deg_s3: float = Field(gt=0)


class WashoutFile(Strict):
    """A washout file (TOML) as read (module docstring).

    Attributes
    ----------
    name : str
        The washout's name.
    notes : list of str
        Caveats printed with results.
    rate_hz : float
        Step rate (Hz), 60–1000.
    input : InputChecks
        Absurd-input limits.
    surge, sway, heave : Translational
        The translational channels.
    tilt : Tilt
        Tilt coordination.
    roll, pitch, yaw : Rotational
        The rotational channels.
    safety : Safety
        Stale timeout and trajectory jerk limits.
    sources : dict of str to str
        Where each value comes from, by key.
    """

    name: str
    notes: list[str] = []
    rate_hz: float = Field(ge=60, le=1000)
    input: InputChecks
    surge: Translational
    sway: Translational
    heave: Translational
    tilt: Tilt
    roll: Rotational
    pitch: Rotational
    yaw: Rotational
    safety: Safety
    sources: dict[str, str] = {}


def resolve(name_or_path: str | Path) -> Path:
    """A shipped washout by name ("train") or a file path.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped washout's name, or the path of a .toml file.

    Returns
    -------
    Path
        The file: the shipped one when a name matches and it is not a .toml path.
    """
    path = Path(name_or_path)
    shipped = WASHOUTS / f"{name_or_path}.toml"
    return path if path.suffix == ".toml" or not shipped.exists() else shipped


def load_washout(name_or_path: str | Path = "train") -> tuple[WashoutFile, str]:
    """Read a washout file and check that every filter is stable (`check`).

    Parameters
    ----------
    name_or_path : str or Path, default "train"
        A shipped washout's name or a file path (`resolve`).

    Returns
    -------
    spec : WashoutFile
        The file as read.
    source : str
        Its path.

    Raises
    ------
    InputError
        An unreadable file, a key missing or out of range, or an unstable filter, naming
        the file and the key.

    Examples
    --------
    >>> spec, source = load_washout("train")
    >>> spec.rate_hz, source.endswith("train.toml")
    (100.0, True)
    """
    path = resolve(name_or_path)
    spec = validate(WashoutFile, read_toml(path), str(path))
    check(spec, str(path))
    return spec, str(path)


def check(spec: WashoutFile, source: str) -> None:
    """Refuse parameters that make a filter unstable, marginal or too fast for the rate.

    Parameters
    ----------
    spec : WashoutFile
        The washout.
    source : str
        Its file, for the error message.

    Raises
    ------
    InputError
        A corner or damping ratio not > 0, or a corner ω·(1 + ζ) at or past the Nyquist
        rate π·rate_hz (rad/s), naming the key.

    Examples
    --------
    >>> spec, _ = load_washout("train")
    >>> check(spec.model_copy(update={"tilt": spec.tilt.model_copy(update={"zeta": 0.0})}), "w.toml")
    Traceback (most recent call last):
    railride.errors.InputError: w.toml: tilt.zeta: must be > 0, got 0: the filter has a pole at s = 0 (marginal: no return to neutral)
    """
    nyquist = math.pi * spec.rate_hz
    items: list[tuple[str, Translational | Tilt | Rotational, tuple[str, ...]]] = [
        (d, getattr(spec, d), ("omega_rad_s", "zeta", "omega_b_rad_s"))
        for d in ("surge", "sway", "heave")
    ]
    items += [("tilt", spec.tilt, ("omega_rad_s", "zeta"))]
    items += [(d, getattr(spec, d), ("omega_rad_s", "zeta")) for d in ("roll", "pitch", "yaw")]
    for section, values, keys in items:
        for key in keys:
            value = getattr(values, key)
            if not value > 0:
                kind = (
                    "a pole at s = 0 (marginal: no return to neutral)"
                    if value == 0
                    else "a pole in the right half-plane (unstable)"
                )
                raise InputError(
                    f"must be > 0, got {value:g}: the filter has {kind}",
                    source=source,
                    key=f"{section}.{key}",
                )
            if key != "zeta" and value * (1 + values.zeta) >= nyquist:
                raise InputError(
                    f"{value:g} rad/s is too fast for {spec.rate_hz:g} Hz "
                    f"(poles past the Nyquist rate {nyquist:.0f} rad/s)",
                    source=source,
                    key=f"{section}.{key}",
                )


def _second(omega: float, zeta: float) -> list[float]:
    return [1.0, 2 * zeta * omega, omega * omega]


def channels(spec: WashoutFile) -> tuple[np.ndarray, ...]:
    """Continuous state space of the eight channels, block-diagonal.

    Parameters
    ----------
    spec : WashoutFile
        The washout.

    Returns
    -------
    A, B, C, D : ndarray
        Shapes (n, n), (n, 8), (8, n), (8, 8): inputs a_I (m/s², 3), dynamic f_x, f_y
        (m/s², 2) and the Euler rates (rad/s, 3); outputs the positions x, y, z (m), the tilt
        low-pass x, y (m/s²) and the roll, pitch, yaw angles (rad).

    Examples
    --------
    >>> spec, _ = load_washout("train")
    >>> [M.shape for M in channels(spec)]
    [(19, 19), (19, 8), (8, 19), (8, 8)]
    """
    blocks = []
    for d in ("surge", "sway", "heave"):
        t = getattr(spec, d)
        den = np.polymul(_second(t.omega_rad_s, t.zeta), [1.0, t.omega_b_rad_s])
        blocks.append(tf2ss([1.0, 0.0], den))
    for _ in range(2):
        w = spec.tilt.omega_rad_s
        blocks.append(tf2ss([w * w], _second(w, spec.tilt.zeta)))
    for d in ("roll", "pitch", "yaw"):
        r = getattr(spec, d)
        blocks.append(tf2ss([1.0, 0.0], _second(r.omega_rad_s, r.zeta)))
    return tuple(block_diag(*(b[i] for b in blocks)) for i in range(4))


@dataclass
class Cue:
    """One washout output: the pose asked for and its tilt part.

    Attributes
    ----------
    pose : ndarray, shape (6,)
        x, y, z (m), roll, pitch, yaw (rad) from neutral.
    tilt : ndarray, shape (2,)
        Roll and pitch of tilt coordination (rad).
    """

    pose: np.ndarray  # (6,) x, y, z, roll, pitch, yaw from neutral
    tilt: np.ndarray  # (2,) roll, pitch of tilt coordination


class Washout:
    """The discrete washout at step ``1/rate_hz``; `step` takes f and ω at the driver's seat.

    Parameters
    ----------
    spec : WashoutFile
        The washout (checked by `load_washout`).

    References
    ----------
    L. D. Reid and M. A. Nahon, "Flight simulation motion-base drive algorithms: Part 1 —
    Developing and testing the equations", UTIAS Report No. 296, University of Toronto,
    1985 (the classical washout).

    Examples
    --------
    A sustained lateral specific force of 1 m/s² ends in tilt coordination: roll =
    asin(k_f·f_y/g) = asin(0.8/g) = 4.679°, the sway washed back to neutral.

    >>> import numpy as np
    >>> spec, _ = load_washout("train")
    >>> washout = Washout(spec)
    >>> for _ in range(2000):
    ...     cue = washout.step([0.0, 1.0, GRAVITY], [0.0, 0.0, 0.0])
    >>> round(float(np.degrees(cue.tilt[0])), 3), bool(abs(cue.pose[1]) < 1e-3)
    (4.679, True)
    """

    def __init__(self, spec: WashoutFile):
        self.spec = spec
        self.dt = 1.0 / spec.rate_hz
        Phi, Gamma, C, _D, _ = cont2discrete(channels(spec), self.dt, method="zoh")
        self.Phi, self.Gamma, self.C = (np.ascontiguousarray(m) for m in (Phi, Gamma, C))
        trans = [getattr(spec, d) for d in ("surge", "sway", "heave")]
        rot = [getattr(spec, d) for d in ("roll", "pitch", "yaw")]
        self.k_f = np.array([t.scale for t in trans])
        self.lim_f = np.array([t.limit_m_s2 for t in trans])
        self.k_w = np.array([r.scale for r in rot])
        self.lim_w = np.radians([r.limit_deg_s for r in rot])
        self.tilt_rate = math.radians(spec.tilt.rate_limit_deg_s) * self.dt
        self.tilt_max = math.sin(math.radians(spec.tilt.max_deg))
        self.reset()
        self.step(GRAVITY * E_Z, np.zeros(3))  # compile, or load from numba's cache, now
        self.reset()

    def reset(self) -> None:
        """Zero state: neutral pose, no tilt."""
        self.x = np.zeros(self.Phi.shape[0])
        self.tilt = np.zeros(2)
        self.beta = np.zeros(3)

    def step(self, f: np.ndarray, omega: np.ndarray) -> Cue:
        """Advance one step with f and ω held over it.

        The inputs are copied into new float arrays, the type compiled at construction: a
        view or a read-only array would make numba compile another version in the middle
        of a run.

        Parameters
        ----------
        f : array_like, shape (3,)
            Specific force at the seat (m/s²), package axes.
        omega : array_like, shape (3,)
            Angular rate (rad/s, body axes).

        Returns
        -------
        Cue
            The pose asked for.
        """
        pose = _step(
            self.Phi,
            self.Gamma,
            self.C,
            self.k_f,
            self.lim_f,
            self.k_w,
            self.lim_w,
            self.tilt_rate,
            self.tilt_max,
            self.x,
            self.tilt,
            self.beta,
            np.array(f, dtype=float),
            np.array(omega, dtype=float),
        )
        return Cue(pose, self.tilt.copy())


@numba.njit(cache=True)
def _step(Phi, Gamma, C, k_f, lim_f, k_w, lim_w, tilt_rate, tilt_max, x, tilt, beta, f, omega):
    """One washout step: updates the filter state x, the tilt (roll, pitch; rad) and
    β (the last pose's roll, pitch, yaw; rad) in place and returns the pose (m, rad)."""
    roll, pitch = beta[0], beta[1]
    R = rotation(roll, pitch, beta[2])
    u = np.empty(8)  # a_I (3), dynamic f_x, f_y (2), Euler rates (3)
    f_s, w = np.empty(3), np.empty(3)
    for i in range(3):
        dyn = min(max(k_f[i] * (f[i] - GRAVITY * E_Z[i]), -lim_f[i]), lim_f[i])
        f_s[i] = dyn + GRAVITY * E_Z[i]
        if i < 2:
            u[3 + i] = dyn
        w[i] = min(max(k_w[i] * omega[i], -lim_w[i]), lim_w[i])
    for i in range(3):
        u[i] = R[i, 0] * f_s[0] + R[i, 1] * f_s[1] + R[i, 2] * f_s[2] - GRAVITY * E_Z[i]
    sr, cr, cp = math.sin(roll), math.cos(roll), math.cos(pitch)
    qs = w[1] * sr + w[2] * cr
    u[5], u[6], u[7] = w[0] + qs * math.tan(pitch), w[1] * cr - w[2] * sr, qs / cp
    free, forced = _matvec(Phi, x), _matvec(Gamma, u)
    for i in range(x.size):
        x[i] = free[i] + forced[i]
    y = _matvec(C, x)  # positions (3), tilt low-pass x, y (2), angles (3)
    target = (
        math.asin(min(max(y[4] / GRAVITY, -tilt_max), tilt_max)),
        -math.asin(min(max(y[3] / GRAVITY, -tilt_max), tilt_max)),
    )
    pose = np.empty(6)
    for i in range(3):
        pose[i] = y[i]
    for i in range(2):
        tilt[i] += min(max(target[i] - tilt[i], -tilt_rate), tilt_rate)
        pose[3 + i] = y[5 + i] + tilt[i]
    pose[5] = y[7]
    for i in range(3):
        beta[i] = pose[3 + i]
    return pose


@numba.njit(cache=True)
def _matvec(M, v):
    """M·v."""
    out = np.zeros(M.shape[0])
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            out[i] += M[i, j] * v[j]
    return out


def platform_specific_force(pose: np.ndarray, accel: np.ndarray) -> np.ndarray:
    """Specific force felt on a platform at ``pose`` accelerating by ``accel``: Rᵀ·(a + g·e_z).

    Parameters
    ----------
    pose : ndarray, shape (6,)
        Pose (m, rad); only the angles count.
    accel : array_like, shape (3,)
        Acceleration of the platform (m/s², base axes).

    Returns
    -------
    ndarray, shape (3,)
        Specific force (m/s², platform axes).

    Examples
    --------
    At rest rolled by 0.1 rad: (0, g sin φ, g cos φ).

    >>> import numpy as np
    >>> platform_specific_force(np.array([0, 0, 0, 0.1, 0, 0]), np.zeros(3)).round(6).tolist()
    [0.0, 0.979031, 9.757658]
    """
    R = rotation(pose[3], pose[4], pose[5])
    return R.T @ (np.asarray(accel, dtype=float) + GRAVITY * E_Z)
