"""The exact engine: closed-form cases, agreement of its paths, convergence, energy."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from railride.engine import Simulation, discretize, simulate, state_space
from railride.engine.excitation import delays, lead_motion, rail_inputs, wheel_positions
from railride.model.assembly import assemble
from railride.model.description import Body, BodyPoint, InputPoint, ModelDescription, SpringDamper
from railride.model.outputs import Output
from railride.track import CosineBump


def oscillator(k=4.0e5, c=2.0e3, m=1.0e3):
    """One mass on a spring-damper to a moving base (the rail)."""
    body = Body("mass", "mass", m, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), ("z",))
    element = SpringDamper(
        "spring",
        "spring",
        InputPoint("base", 0.0, "left"),
        BodyPoint("mass", (0.0, 0.0, 0.0)),
        (0, 0, 1),
        k,
        c,
    )
    return assemble(ModelDescription("oscillator", (body,), (element,)))


def test_free_response_is_exact_for_any_step():
    k, c, m = 4.0e5, 2.0e3, 1.0e3
    model = oscillator(k, c, m)
    system = state_space(model, [Output("z", "displacement", "mass")])
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - zeta**2)
    for dt in (1e-4, 7e-3, 0.05):  # the last is longer than the period (0.31 s / 6)
        t = np.arange(200) * dt
        y = simulate(discretize(system, dt), np.zeros((2, t.size)), x0=[0.01, 0.0])[0]  # w, ẇ
        exact = 0.01 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
        assert np.max(np.abs(y - exact)) < 1e-12


@pytest.mark.parametrize("hold", ["foh", "hermite"])
def test_holds_are_exact_for_a_ramp_base(hold):
    """Base displacement w = r·t: both holds represent it exactly, so samples are exact."""
    k, m, r = 4.0e5, 1.0e3, 0.02
    model = oscillator(k, 0.0, m)
    system = state_space(model, [Output("z", "displacement", "mass")])
    dt = 2e-3
    t = np.arange(500) * dt
    u = np.vstack([r * t, np.full(t.size, r)])  # w and ẇ
    y = simulate(discretize(system, dt, hold), u)[0]
    wn = np.sqrt(k / m)
    exact = r * (t - np.sin(wn * t) / wn)
    assert np.max(np.abs(y - exact)) < 1e-12


def test_hermite_hold_is_exact_for_a_cubic_base():
    """w = c·t³ is a cubic on every step: the Hermite hold reproduces it exactly."""
    k, c_damp, m, c = 4.0e5, 3.0e3, 1.0e3, 0.5
    model = oscillator(k, c_damp, m)
    system = state_space(model, [Output("z", "displacement", "mass")])
    dt = 5e-3
    t = np.arange(300) * dt
    y = simulate(discretize(system, dt), np.vstack([c * t**3, 3 * c * t**2]))[0]
    sol = solve_ivp(
        lambda tt, x: system.A @ x + system.B @ [c * tt**3, 3 * c * tt**2],
        (0, t[-1]),
        [0.0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-15,
        t_eval=t,
    )
    assert np.max(np.abs(y - sol.y[0])) < 1e-9 * np.abs(sol.y[0]).max()


@pytest.mark.parametrize(
    "speeds", [(20.0, 55.0), (20.0, 35.0, 55.0), tuple(np.linspace(15, 60, 13))]
)
def test_stepping_modal_and_recurrence_agree(seed, speeds):
    """Per-mode filters (few cases), one time loop (many), direct or tabled free response."""
    _, model = seed
    outputs = [
        Output("a", "acceleration", "car_body", (6.0, 0.5, 0.0)),
        Output("d", "deflection", element="primary_2_right"),
    ]
    system = state_space(model, outputs, forces=False)
    discrete = discretize(system, 1e-3)
    t = np.arange(3000) * 1e-3
    u = rail_inputs(
        model, system, CosineBump(0.03, 1.0, 2.0, right=False), [lead_motion(v, t) for v in speeds]
    )
    u = np.pad(u, ((0, 0), (0, 0), (0, t.size - u.shape[-1])))  # the full record, to step it
    modal = simulate(discrete, u, method="modal")
    loop = simulate(discrete, u, method="recurrence")
    sim = Simulation(discrete)
    sim.reset(u0=u[-1, :, 0])
    stepped = np.array([sim.step(u[-1, :, k]) for k in range(t.size)]).T
    scale = np.abs(loop).max(axis=-1, keepdims=True)
    assert np.max(np.abs(modal - loop) / scale) < 1e-9
    assert np.max(np.abs(stepped - loop[-1]) / scale[-1]) < 1e-12


def test_bump_reaches_each_wheelset_at_the_delay_of_eq_14(seed):
    vehicle, model = seed
    g = vehicle.parameters.geometry
    lb, ld, v = g.bogie_half_spacing, g.wheelbase_half, 30.0
    expected = [0.0, 2 * ld / v, 2 * lb / v, (2 * lb + 2 * ld) / v]
    per_wheelset = {
        c.name.rsplit("_", 1)[0]: d for c, d in zip(model.inputs, delays(model, v), strict=True)
    }
    assert [per_wheelset[f"rail_{j}"] for j in (1, 2, 3, 4)] == pytest.approx(expected, abs=1e-12)
    # and the input records start rising at those times (eq. 13)
    t = np.arange(6000) * 1e-4
    system = state_space(model, [Output("z", "displacement", "car_body")], forces=False)
    u = rail_inputs(model, system, CosineBump(0.03, 1.0), [lead_motion(v, t)])[0]
    # records stop once every wheel has passed the bump
    assert u.shape[-1] == int(np.ceil(((2 * lb + 2 * ld) + 1.0) / v / 1e-4)) + 1
    for channel in model.inputs:  # each rail's height record w (the slopes ẇ follow them)
        row = u[system.inputs.index(f"w:{channel.name}")]
        first = t[np.flatnonzero(row > 0)[0]]
        assert first == pytest.approx(per_wheelset[channel.name.rsplit("_", 1)[0]], abs=1.01e-4)
    s = wheel_positions(model, np.array([v * 1.0]))
    assert s.max() == pytest.approx(v)


@pytest.mark.slow
def test_against_an_independent_stiff_integrator(seed):
    """DOP853 at tight tolerance on the continuous model: the same bump response."""
    _, model = seed
    v, H, L = 45.0, 0.03, 1.0
    system = state_space(model, [Output("a", "acceleration", "car_body")], forces=False)
    dt = 1e-3
    t = np.arange(500) * dt
    y = simulate(
        discretize(system, dt),
        rail_inputs(model, system, CosineBump(H, L), [lead_motion(v, t)]),
        n_samples=t.size,
    )[0, 0]
    td = delays(model, v)

    def inputs(time):  # eq. (13) at each wheel: displacement and its rate
        phase = v * (time - td) / L
        inside = (phase >= 0) & (phase <= 1)
        z = np.where(inside, 0.5 * H * (1 - np.cos(2 * np.pi * phase)), 0.0)
        zdot = np.where(inside, 0.5 * H * 2 * np.pi * v / L * np.sin(2 * np.pi * phase), 0.0)
        return np.concatenate([z, zdot])

    sol = solve_ivp(
        lambda tt, x: system.A @ x + system.B @ inputs(tt),
        (0, t[-1]),
        np.zeros(system.A.shape[0]),
        method="DOP853",
        rtol=1e-10,
        atol=1e-13,
        max_step=L / v / 20,
        t_eval=t,
    )
    reference = np.array(
        [system.C @ sol.y[:, k] + system.D @ inputs(tk) for k, tk in enumerate(t)]
    )[:, 0]
    peak = np.abs(reference).max()
    assert np.abs(y).max() == pytest.approx(peak, rel=1e-4)
    # locally O(dt²) where the bump's curvature jumps (its ends fall between samples)
    assert np.max(np.abs(y - reference)) < 2e-3 * peak


@pytest.mark.slow
def test_first_order_hold_misses_the_peak_by_1_percent_at_60_m_s(seed):
    """The figure docs/validation.md quotes: with a first-order hold of the rail inputs at
    1 ms the peak car body acceleration at 60 m/s is 1.0 % below DOP853's (rtol 1e-11);
    the cubic Hermite hold, 0.1 %."""
    _, model = seed
    v, H, L = 60.0, 0.03, 1.0
    system = state_space(model, [Output("a", "acceleration", "car_body")], forces=False)
    t = np.arange(600) * 1e-3
    u = rail_inputs(model, system, CosineBump(H, L), [lead_motion(v, t)])
    td = delays(model, v)

    def inputs(time):
        phase = v * (time - td) / L
        inside = (phase >= 0) & (phase <= 1)
        return np.concatenate(
            [
                np.where(inside, 0.5 * H * (1 - np.cos(2 * np.pi * phase)), 0.0),
                np.where(inside, np.pi * H * v / L * np.sin(2 * np.pi * phase), 0.0),
            ]
        )

    sol = solve_ivp(
        lambda tt, x: system.A @ x + system.B @ inputs(tt),
        (0, t[-1]),
        np.zeros(system.A.shape[0]),
        method="DOP853",
        rtol=1e-11,
        atol=1e-14,
        max_step=L / v / 40,
        t_eval=t,
    )
    peak = np.abs(
        [system.C[0] @ sol.y[:, k] + system.D[0] @ inputs(tk) for k, tk in enumerate(t)]
    ).max()
    error = {
        hold: np.abs(simulate(discretize(system, 1e-3, hold), u, n_samples=t.size)[0, 0]).max()
        / peak
        - 1
        for hold in ("foh", "hermite")
    }
    assert round(100 * abs(error["foh"]), 1) == 1.0
    assert round(100 * abs(error["hermite"]), 1) == 0.1


def test_halving_the_time_step_changes_little(seed):
    """Halving dt on the (1 − cos) bump at 60 m/s moves samples and Wz by < 0.5 %."""
    from railride.comfort import wz_lines_weighted

    _, model = seed
    system = state_space(model, [Output("a", "acceleration", "car_body")], forces=False)
    results = []
    for dt in (1e-3, 5e-4):
        t = np.arange(int(round(10 / dt))) * dt
        y = simulate(
            discretize(system, dt),
            rail_inputs(model, system, CosineBump(0.03, 1.0), [lead_motion(60.0, t)]),
            n_samples=t.size,
        )
        results.append((y[0, 0], dt))
    (coarse, dt1), (fine, _) = results
    assert np.max(np.abs(coarse - fine[::2])) < 5e-3 * np.abs(fine).max()
    wz_coarse = wz_lines_weighted(coarse, 1 / dt1).wz
    wz_fine = wz_lines_weighted(fine[::2], 1 / dt1).wz
    assert wz_coarse == pytest.approx(wz_fine, rel=5e-3)


def test_free_decay_loses_energy(seed):
    _, model = seed
    system = state_space(model, [Output("z", "displacement", "car_body")], forces=False)
    discrete = discretize(system, 1e-3)
    n = model.ndof
    x = np.zeros(2 * n)
    x[model.dof_index("car_body.z")] = 0.02
    x[n + model.dof_index("bogie_1.pitch")] = 0.05
    energy = []
    for _ in range(5000):
        q, qd = x[:n], x[n:]
        energy.append(0.5 * qd @ model.M @ qd + 0.5 * q @ model.K @ q)
        x = discrete.Phi @ x
    energy = np.array(energy)
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    assert energy[-1] < 1e-6 * energy[0]
