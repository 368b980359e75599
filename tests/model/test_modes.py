"""Modes against closed forms: one entry per oscillatory pair, overdamped modes from their
two real roots with ωn = √(λ1 λ2) and ζ = −(λ1 + λ2)/(2ωn) > 1."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from railride.model.assembly import assemble
from railride.model.description import Body, InputPoint, ModelDescription, SpringDamper
from railride.model.modes import modes


def _ground(name, x, k, c):
    return SpringDamper(name, "support", InputPoint(name, x, "left"), _point(x), "z", k, c)


def _point(x):
    from railride.model.description import BodyPoint

    return BodyPoint("b", (x, 0.0, 0.0))


def _model(dofs, springs, mass=1000.0, pitch_inertia=500.0):
    body = Body("b", "block", mass, (1.0, pitch_inertia, 1.0), (0.0, 0.0, 0.0), dofs)
    return assemble(ModelDescription("test", (body,), tuple(springs)))


@pytest.mark.parametrize("zeta", [0.3, 2.2])
def test_single_dof_against_the_closed_form(zeta):
    m, k = 1000.0, 4.0e5  # ωn = 20 rad/s
    wn = math.sqrt(k / m)
    found = modes(_model(("z",), [_ground("s", 0.0, k, 2 * zeta * math.sqrt(k * m))], mass=m))
    assert len(found) == 1
    mode = found[0]
    assert mode.frequency_hz == pytest.approx(wn / (2 * math.pi), rel=1e-10)
    assert mode.damping_ratio == pytest.approx(zeta, rel=1e-10)
    assert mode.overdamped is (zeta > 1)
    if zeta > 1:  # roots −ωn(ζ ± √(ζ² − 1)), no damped frequency
        expected = sorted(-wn * (zeta + s * math.sqrt(zeta**2 - 1)) for s in (1, -1))
        assert sorted(r.real for r in mode.roots) == pytest.approx(expected, rel=1e-10)
        assert mode.damped_frequency_hz == 0.0 and mode.label.endswith("(overdamped)")
        assert mode.eigenvalue.real == pytest.approx(expected[1], rel=1e-10)  # the slowest
    else:
        assert mode.damped_frequency_hz == pytest.approx(
            wn * math.sqrt(1 - zeta**2) / (2 * math.pi), rel=1e-10
        )


def test_two_dofs_with_stiffness_proportional_damping():
    """Bounce and pitch on two supports, C = βK: classical modes with ζ_i = β ω_i / 2, the
    ω_i from det(K − ω²M) = 0 solved by hand here; β makes the upper mode overdamped."""
    m, i_y, k1, k2, a, b, beta = 1000.0, 100.0, 3.0e5, 5.0e5, 1.2, 0.8, 0.04
    springs = [_ground("front", a, k1, beta * k1), _ground("rear", -b, k2, beta * k2)]
    kzz, kzp, kpp = k1 + k2, -(k1 * a - k2 * b), k1 * a * a + k2 * b * b  # pitch θ: z = −xθ
    # (kzz − mω²)(kpp − Iω²) − kzp² = 0 → m I ω⁴ − (kzz I + kpp m) ω² + kzz kpp − kzp² = 0
    p, q, r = m * i_y, -(kzz * i_y + kpp * m), kzz * kpp - kzp**2
    w2 = sorted((-q + s * math.sqrt(q * q - 4 * p * r)) / (2 * p) for s in (-1, 1))
    omega = [math.sqrt(v) for v in w2]
    zetas = [beta * w / 2 for w in omega]
    assert zetas[0] < 1 < zetas[1]  # the case this test is for
    found = modes(_model(("z", "pitch"), springs, m, i_y))
    assert len(found) == 2
    for mode, w, z in zip(found, omega, zetas, strict=True):
        assert mode.frequency_hz == pytest.approx(w / (2 * math.pi), rel=1e-9)
        assert mode.damping_ratio == pytest.approx(z, rel=1e-9)
    assert [mode.overdamped for mode in found] == [False, True]
    assert len(found[1].roots) == 2 and len(found[0].roots) == 1


def test_cli_lists_one_mode_per_dof_with_overdamped_bogie_pitch(seed):
    """`railride modes seed-001 --json`: 17 DOFs, 17 modes; the bogie pitch against √(K/I)
    and C/(2√(K I)) of its diagonal in the assembled matrices: it couples only to the
    wheelsets, whose modes (210 Hz) are 18× higher, so holding them errs by ~(11.6/210)²."""
    _, model = seed
    out = subprocess.run(
        [sys.executable, "-m", "railride", "modes", "seed-001", "--json"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    found = json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert len(found) == model.ndof == 17
    i = model.dof_index("bogie_1.pitch")
    for matrix in (model.K, model.C):
        assert {model.dofs[j].split(".")[0] for j in np.flatnonzero(matrix[i]) if j != i} == {
            "wheelset_1",
            "wheelset_2",
        }
    kk, cc, ii = model.K[i, i], model.C[i, i], model.M[i, i]
    # front and rear bogie pitch are one double mode: any two shapes of it may be listed
    pitch = [m for m in found if "bogie" in m["label"] and "pitch" in m["label"]]
    assert len(pitch) == 2
    for mode in pitch:
        assert mode["frequency_hz"] == pytest.approx(math.sqrt(kk / ii) / (2 * math.pi), rel=5e-3)
        assert mode["damping_ratio"] == pytest.approx(cc / (2 * math.sqrt(kk * ii)), rel=5e-3)
        assert mode["overdamped"] is True and mode["damping_ratio"] > 1
        assert mode["label"].endswith("(overdamped)")
    table = subprocess.run(
        [sys.executable, "-m", "railride", "modes", "seed-001"],
        capture_output=True,
        text=True,
        check=True,
        env={**__import__("os").environ, "COLUMNS": "200"},
    ).stdout
    assert f"{pitch[0]['frequency_hz']:.3f}" in table and "overdamped" in table
