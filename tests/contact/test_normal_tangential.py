"""Hertz against its closed forms; Kalker's coefficients against his table; FASTSIM and Polach
against Kalker's linear theory at small creep and μN at large creep."""

from pathlib import Path

import numpy as np
import pytest
from scipy.special import ellipe, ellipk

from railride.contact.creep import Polach, fastsim, kalker_coefficients, kalker_linear, polach
from railride.contact.hertz import combined_modulus, ellipse

G, NU = 8.2e10, 0.28  # Manchester contact benchmark steel
E_STAR = combined_modulus(2 * G * (1 + NU), NU)


def test_hertz_circle_closed_form():
    R, N = 0.3, 5e4  # sphere-on-plane equivalent: A = B = 1/(2R)
    e = ellipse(1 / (2 * R), 1 / (2 * R), N, E_STAR)
    a = (3 * N * R / (4 * E_STAR)) ** (1 / 3)
    assert e.a == pytest.approx(a, rel=1e-9) and e.b == pytest.approx(a, rel=1e-9)
    assert e.approach == pytest.approx(a * a / R, rel=1e-9)
    assert e.p0 == pytest.approx(3 * N / (2 * np.pi * a * a), rel=1e-9)
    assert e.m == pytest.approx(1.0) and e.n == pytest.approx(1.0)
    assert E_STAR == pytest.approx(G / (1 - NU))


def test_combined_modulus_of_two_materials_each_defaulting_on_its_own():
    """1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2 written out: steel (210 GPa, 0.3) on aluminium
    (70 GPa); a second modulus without its ratio takes the first's (it raised a TypeError)."""
    steel, alu = (1 - 0.3**2) / 210e9, (1 - 0.33**2) / 70e9
    assert combined_modulus(210e9, 0.3, 70e9, 0.33) == pytest.approx(1 / (steel + alu), rel=1e-12)
    assert combined_modulus(210e9, 0.3, 70e9) == pytest.approx(
        1 / (steel + (1 - 0.3**2) / 70e9), rel=1e-12
    )
    assert combined_modulus(210e9, 0.3, nu2=0.33) == pytest.approx(
        1 / (steel + (1 - 0.33**2) / 210e9), rel=1e-12
    )


def test_hertz_ellipse_satisfies_its_defining_relations():
    A, B, N = 1 / (2 * 0.46), 1 / (2 * 0.08), 1e4  # wheel rolling radius, rail crown
    e = ellipse(A, B, N, E_STAR)
    assert e.a > e.b  # long along the smaller curvature
    k = e.b / e.a
    m = 1 - k * k
    K, E = ellipk(m), ellipe(m)
    assert B / A == pytest.approx((E / k**2 - K) / (K - E), rel=1e-3)  # Johnson (4.39)
    assert e.p0 * np.pi * e.a * e.b * 2 / 3 == pytest.approx(N)
    swapped = ellipse(B, A, N, E_STAR)
    assert swapped.a == pytest.approx(e.b) and swapped.b == pytest.approx(e.a)
    assert (k**2) == pytest.approx((A / B) ** (4 / 3), rel=0.06)  # Greenwood's b/a ≈ (A/B)^(2/3)
    # the approach is both bodies' displacement at the centre under the Hertz pressure (Boussinesq):
    # δ = 1/(πE*) ∬ p/r dA = p0/(4E*) ∮ R(θ) dθ, R(θ) the ellipse's radius at θ
    theta = np.linspace(0, 2 * np.pi, 20001)
    R = 1 / np.sqrt(np.cos(theta) ** 2 / e.a**2 + np.sin(theta) ** 2 / e.b**2)
    assert e.approach == pytest.approx(e.p0 / (4 * E_STAR) * np.trapezoid(R, theta), rel=1e-4)
    big = ellipse(A, B, 8 * N, E_STAR)
    assert big.a / e.a == pytest.approx(2.0) and big.approach / e.approach == pytest.approx(4.0)


# Kalker 1990 Table E.3 (as printed; typed here independently of src/railride/contact/data/kalker.toml)
TABLE = [  # g, a<=b?, nu, C11, C22, C23
    (0.1, True, 0.0, 2.51, 2.51, 0.334),
    (0.5, True, 0.25, 3.62, 3.01, 0.929),
    (1.0, True, 0.5, 5.20, 3.98, 1.63),
    (0.6, False, 0.25, 4.78, 4.50, 2.23),
    (0.1, False, 0.5, 12.9, 16.0, 18.0),
    (0.3, False, 0.0, 5.57, 5.57, 3.79),
]


@pytest.mark.slow
@pytest.mark.parametrize("g, a_le_b, nu, c11, c22, c23", TABLE)
def test_kalker_coefficients_at_tabulated_points(g, a_le_b, nu, c11, c22, c23):
    ratio = g if a_le_b else 1 / g
    got = kalker_coefficients(ratio, nu)
    assert got == pytest.approx((c11, c22, c23), abs=5e-3)


def test_kalker_coefficients_between_table_points_and_limits():
    c = kalker_coefficients(0.55, 0.25)
    assert c[0] == pytest.approx(0.5 * (3.62 + 3.72), abs=1e-9)  # linear between rows
    c0 = kalker_coefficients(np.array([0.1, 0.4, 2.0]), 0.0)
    assert np.allclose(c0[0], c0[1])  # ν = 0: C11 = C22
    assert kalker_coefficients(0.1, 0.25)[0] == pytest.approx(
        np.pi**2 / (4 * 0.75), rel=0.01
    )  # g → 0


A, B, N, MU = 6e-3, 4e-3, 1e5, 0.3


@pytest.mark.slow
def test_fastsim_tends_to_kalker_at_small_creep_and_to_mu_n_at_large():
    for creep in ((1e-6, 0, 0), (0, 1e-6, 0), (0, 0, 1e-4), (4e-7, -3e-7, 2e-5)):
        lin = kalker_linear(A, B, N, MU, G, NU, *creep, saturate=False)
        fs = fastsim(A, B, N, MU, G, NU, *creep)
        assert np.hypot(*fs) == pytest.approx(np.hypot(*lin), rel=0.015)
    for creep in ((0.05, 0, 0), (0, -0.05, 0), (0.03, 0.04, 0)):
        fs = fastsim(A, B, N, MU, G, NU, *creep)
        assert np.hypot(*fs) == pytest.approx(MU * N, rel=0.01)
        assert fs[0] * creep[0] <= 0 and fs[1] * creep[1] <= 0  # opposes the creepage
    fx, fy = fastsim(A, B, N, MU, G, NU, 0.03, 0.04, 0)
    c11, c22, _ = kalker_coefficients(A / B, NU)
    # FASTSIM's known limit: in full slip the traction keeps the direction (ξ/L1, η/L2) of its
    # elastic increments, i.e. (C11 ξ, C22 η), not that of the creepage (Kalker 1982)
    assert fy / fx == pytest.approx(c22 * 0.04 / (c11 * 0.03), rel=1e-3)


def test_kalker_linear_closed_form_and_saturation():
    c11, c22, c23 = kalker_coefficients(A / B, NU)
    fx, fy = kalker_linear(A, B, N, MU, G, NU, 1e-4, 2e-4, 0.1, saturate=False)
    assert fx == pytest.approx(-G * A * B * c11 * 1e-4)
    assert fy == pytest.approx(-G * A * B * (c22 * 2e-4 + np.sqrt(A * B) * c23 * 0.1))
    fx, _ = kalker_linear(A, B, N, MU, G, NU, 1.0, 0, 0)
    assert fx == pytest.approx(-MU * N)
    u = 1.5
    xi = u * MU * N / (G * A * B * c11)
    assert kalker_linear(A, B, N, MU, G, NU, xi, 0, 0)[0] == pytest.approx(
        -MU * N * (u - u * u / 3 + u**3 / 27)
    )


def test_polach_limits_and_falling_friction():
    constant = Polach(kA=1.0, kS=1.0, mu0=MU, A=1.0, B=0.0)  # Polach 1999: no reduction, no fall
    lin = kalker_linear(A, B, N, MU, G, NU, 1e-6, 2e-6, 0, saturate=False)
    p = polach(A, B, N, G, NU, 1e-6, 2e-6, 0, 10.0, constant)
    assert np.hypot(*p) == pytest.approx(np.hypot(*lin), rel=1e-4)  # Polach: along the creepage
    assert p[1] / p[0] == pytest.approx(2.0)
    for creep in ((1e-6, 0), (0, 1e-6)):
        assert np.allclose(
            polach(A, B, N, G, NU, *creep, 0, 10.0, constant),
            kalker_linear(A, B, N, MU, G, NU, *creep, 0, saturate=False),
            rtol=1e-4,
            atol=1e-12,
        )
    assert np.hypot(*polach(A, B, N, G, NU, 0.3, 0, 0, 10.0, constant)) == pytest.approx(
        MU * N, rel=0.01
    )
    reduced = Polach(kA=0.6, kS=0.2, mu0=MU, A=1.0, B=0.0)
    assert polach(A, B, N, G, NU, 1e-7, 0, 0, 10.0, reduced)[0] == pytest.approx(
        0.4 * lin[0] / 10, rel=1e-3
    )
    falling = Polach(kA=1.0, kS=1.0, mu0=0.4, A=0.5, B=0.5)
    for creep, speed in ((0.05, 20.0), (0.5, 30.0)):  # slip velocity w = 1 and 15 m/s
        w = creep * speed
        fast = polach(A, B, N, G, NU, creep, 0, 0, speed, falling)[0]
        assert -fast == pytest.approx(N * 0.4 * (0.5 + 0.5 * np.exp(-0.5 * w)), rel=0.005)
    spin = polach(A, B, N, G, NU, 0, 0, 1e-5, 10.0, constant)
    assert np.allclose(
        spin, kalker_linear(A, B, N, MU, G, NU, 0, 0, 1e-5, saturate=False), rtol=1e-3, atol=1e-9
    )


# Kalker's exact theory on a Hertzian case, computed by CONTACT (tests/contact/data/README.md)
TRACT = np.loadtxt(Path(__file__).parent / "data" / "contact_tractcurv.txt")
EURO = dict(a=6.304e-3, b=12.61e-3, N=106.7e3, mu=0.33)


def test_hertz_matches_contacts_ellipse_for_the_eurosprinter_case():
    e = ellipse(0.8, 0.2814, EURO["N"], G / (1 - NU))
    assert e.a == pytest.approx(EURO["a"], rel=3e-4) and e.b == pytest.approx(EURO["b"], rel=3e-4)


def test_creep_force_curves_against_kalkers_exact_theory():
    xi, exact, contact_fastsim = TRACT.T
    scale = EURO["mu"] * EURO["N"]
    fs = fastsim(EURO["a"], EURO["b"], EURO["N"], EURO["mu"], G, NU, xi, 0, 0)[0] / scale
    assert np.all(np.abs(fs / exact - 1) < 0.05)  # FASTSIM's known band: measured −4.9 … +0.1 %
    assert np.all(np.abs(fs / contact_fastsim - 1) < 0.02)  # CONTACT's own FASTSIM: −1.7 … 0 %
    lin = kalker_linear(EURO["a"], EURO["b"], EURO["N"], EURO["mu"], G, NU, xi, 0, 0)[0] / scale
    assert np.all(np.abs(lin / exact - 1) < 0.045)  # Johnson–Vermeulen saturation: −4.0 … +0.1 %
    p = polach(
        EURO["a"],
        EURO["b"],
        EURO["N"],
        G,
        NU,
        xi,
        0,
        0,
        10.0,
        Polach(1.0, 1.0, EURO["mu"], 1.0, 0.0),
    )[0]
    assert np.all(np.abs(p / scale / exact - 1) < 0.065)  # Polach 1999: −6.1 … +4.8 %
