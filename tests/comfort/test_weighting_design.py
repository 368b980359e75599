"""ISO 8041-1 digital weightings, stage by stage: the bilinear map against its closed form,
each stage's section at its own corner, and what `tolerance_check` reads (the frequencies,
the Table 4 region edges, the variant, the design)."""

import math

import numpy as np
import pytest
from scipy import signal

from railride.comfort import weighting as w
from railride.comfort import weighting_design
from railride.errors import InputError

# ISO 8041-1 Table 4, whole-body: ft1..ft4 = 10^-0.6, 10^-0.2, 10^1.8, 10^2.2 Hz
FT = tuple(10.0**x for x in (-0.6, -0.2, 1.8, 2.2))


def butterworth_lowpass(f_corner):
    """A second-order Butterworth low-pass at f_corner (Hz), polynomials in s (rad/s)."""
    wc = 2 * math.pi * f_corner
    return np.array([wc**2]), np.array([1.0, math.sqrt(2) * wc, wc**2])


def row_magnitude(row, f, fs):
    _, h = signal.sosfreqz(np.atleast_2d(row), worN=np.atleast_1d(f), fs=fs)
    return np.abs(h)


@pytest.mark.parametrize("ratio", [0.05, 0.3, 0.44])
def test_a_prewarped_stage_is_exact_at_its_corner(ratio):
    # pre-warping maps the corner to itself: a Butterworth stage is 1/√2 (−3 dB) there
    fs = 200.0
    num, den = butterworth_lowpass(ratio * fs)
    row = weighting_design._bilinear_stage(num, den, ratio * fs, fs)
    assert row_magnitude(row, ratio * fs, fs)[0] == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    assert row[3] == 1.0  # scipy's sos form: a0 = 1


@pytest.mark.parametrize("ratio", [0.45, 0.46, 0.6])
def test_a_corner_from_0_45_fs_up_gets_the_plain_bilinear_map(ratio):
    # s = 2 fs (z − 1)/(z + 1): digital f answers as analog Ω = 2 fs tan(π f / fs), so the
    # Butterworth |H|² = 1 / (1 + (Ω/ωc)⁴) at the digital frequencies below
    fs = 200.0
    num, den = butterworth_lowpass(ratio * fs)
    row = weighting_design._bilinear_stage(num, den, ratio * fs, fs)
    f = np.array([5.0, 30.0, 70.0])
    omega = 2 * fs * np.tan(np.pi * f / fs)
    expected = 1 / np.sqrt(1 + (omega / (2 * np.pi * ratio * fs)) ** 4)
    np.testing.assert_allclose(row_magnitude(row, f, fs), expected, rtol=1e-12)


def step_magnitude(f, f5, q5, f6, q6):
    """ISO 8041-1 upward step |(1 + s/(q5 ω5) + (s/ω5)²)/(1 + s/(q6 ω6) + (s/ω6)²)|·(ω5/ω6)²."""
    s = 2j * np.pi * f
    w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
    h = (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2)
    return abs(h) * (f5 / f6) ** 2


@pytest.mark.parametrize("design,fs", [("matched", 200.0), ("bilinear", 1000.0)])
def test_the_high_pass_and_step_sections_are_exact_at_their_corners(design, fs):
    # Wb (ISO 8041-1 Table 3): f1 0.4 Hz, K 1.024; step f5 2.5 Hz Q5 0.90, f6 4 Hz Q6 0.95,
    # its section pre-warped at the geometric centre √(f5 f6) = √10 Hz. Row 0 is the
    # high-pass with K: K/√2 at f1; the step row is the analog step at √10 Hz.
    sos = w.digital_sos("Wb", fs, design=design)
    assert row_magnitude(sos[0], 0.4, fs)[0] == pytest.approx(1.024 / math.sqrt(2), rel=1e-9)
    step = sos[1] if design == "matched" else sos[3]
    centre = math.sqrt(10.0)
    assert row_magnitude(step, centre, fs)[0] == pytest.approx(
        step_magnitude(centre, 2.5, 0.90, 4.0, 0.95), rel=1e-9
    )


def test_the_bilinear_design_has_one_exact_section_per_stage():
    # Wk at 1 kHz: high-pass at f1 0.4 Hz, low-pass at f2 100 Hz (1/√2 each at its corner),
    # the a–v transition (1 + s/ω3)/(1 + s/(Q4 ω4) + (s/ω4)²) with f3 = f4 = 12.5 Hz, Q4 0.63:
    # |1 + j|·Q4 = √2·0.63 at f4; and the step (f5 2.37, Q5 0.91, f6 3.35, Q6 0.91 Hz)
    fs = 1000.0
    sos = w.digital_sos("Wk", fs, design="bilinear")
    assert sos.shape == (4, 6)
    assert row_magnitude(sos[0], 0.4, fs)[0] == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    assert row_magnitude(sos[1], 100.0, fs)[0] == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    assert row_magnitude(sos[2], 12.5, fs)[0] == pytest.approx(math.sqrt(2) * 0.63, rel=1e-9)
    centre = math.sqrt(2.37 * 3.35)
    assert row_magnitude(sos[3], centre, fs)[0] == pytest.approx(
        step_magnitude(centre, 2.37, 0.91, 3.35, 0.91), rel=1e-9
    )


def test_the_checked_frequencies_reach_every_region_edge():
    fs, points = 200.0, 300
    f = weighting_design.checked_frequencies("Wk", fs, points)
    assert f[0] == pytest.approx(FT[0] / 10, rel=1e-9) and f[-1] == fs / 2
    assert np.all(np.diff(f) > 0)
    for edge in FT[:3]:  # ft4 = 158 Hz lies above fs/2
        assert np.min(np.abs(f / edge - 1)) < 1e-12, edge
    assert f.max() <= fs / 2
    # the top octave fs/4 … fs/2 at least points // 3 times, evenly: 50 Hz / 99 apart or less
    top = f[f >= fs / 4]
    assert top.size >= points // 3
    assert np.diff(top).max() <= (fs / 4) / (points // 3 - 1) * (1 + 1e-12)
    # below it, log-spaced: the ratio of neighbours (4000^(1/299)) at most
    low = f[f < fs / 4]
    assert np.max(low[1:] / low[:-1]) <= (fs / 2 / (FT[0] / 10)) ** (1 / (points - 1)) * (1 + 1e-9)
    # with fs/2 above ft4 the fourth edge is checked too
    f = weighting_design.checked_frequencies("Wk", 400.0, points)
    assert np.min(np.abs(f / FT[3] - 1)) < 1e-12


def planted_at(monkeypatch, edge, value, fs=200.0):
    """tolerance_check of Wk against a reference planted so that the deviation is `value` at
    the one frequency `edge` and 0 elsewhere."""

    def reference(key, f, variant="iso8041"):
        _, h = signal.sosfreqz(w.digital_sos(key, fs, variant), worN=f, fs=fs)
        return np.abs(h) / (1.0 + np.where(np.abs(f / edge - 1) < 1e-9, value, 0.0))

    monkeypatch.setattr(weighting_design, "weighting_factor", reference)
    return w.tolerance_check("Wk", fs, points=300)


@pytest.mark.parametrize("edge", [FT[1], FT[2]])
def test_ft2_and_ft3_belong_to_the_central_region(monkeypatch, edge):
    # Table 4: the central region is ft2 ≤ f ≤ ft3 — +12.1 % at an edge fails (a skirt
    # would allow +26 %)
    check = planted_at(monkeypatch, edge, 0.121)
    assert not check["ok"] and check["central"][1] == pytest.approx(0.121)
    assert check["skirts"][1] < 0.121


@pytest.mark.parametrize("edge,fs", [(FT[0], 200.0), (FT[3], 400.0)])
def test_ft1_and_ft4_belong_to_the_tails(monkeypatch, edge, fs):
    # Table 5 tails allow −100 %, the skirts −21 %: −50 % at ft1 or ft4 passes as a tail
    check = planted_at(monkeypatch, edge, -0.5, fs)
    assert check["ok"] and check["tails"][0] == pytest.approx(-0.5)
    assert check["skirts"][0] > -0.5


def test_the_check_reads_the_variant_on_both_sides():
    # EN 12299's coded Wb exceeds ISO 8041's by up to 13.4 % at 16-25 Hz (comfort.md §2.3),
    # beyond the central tolerance of 11 %; each variant's design matches its own analog form
    # to 0.5 % at 400 Hz
    for variant in w.VARIANTS:
        check = w.tolerance_check("Wb", 400.0, variant)
        assert check["ok"], variant
        assert max(-check["central"][0], check["central"][1]) < 0.005, variant
    coded = w.digital_sos("Wb", 400.0, "en12299-coded")
    f = np.geomspace(10.0, 40.0, 200)
    _, h = signal.sosfreqz(coded, worN=f, fs=400.0)
    assert (np.abs(h) / w.weighting_factor("Wb", f) - 1).max() > 0.12  # the two differ


def test_the_result_names_its_rate_and_an_empty_region():
    check = w.tolerance_check("Wk", 400.0)
    assert check["fs"] == 400.0 and isinstance(check["fs"], float)
    assert set(check) == {"fs", "ok", "covered", "central", "skirts", "tails"}
    # at 1 Hz fs/2 = 0.5 Hz < ft2 = 0.63 Hz: no checked frequency is central
    low = w.tolerance_check("Wk", 1.0)
    assert low["central"] is None and low["covered"] is False and low["ok"] is False
    assert low["skirts"] is not None and low["tails"] is not None


def test_the_defaults_are_the_matched_design_and_3000_points():
    default = w.tolerance_check("Wk", 200.0)
    assert default == w.tolerance_check("Wk", 200.0, "iso8041", "matched", 3000)
    assert default != w.tolerance_check("Wk", 200.0, points=2999)
    assert default != w.tolerance_check("Wk", 200.0, design="bilinear")


def test_an_unknown_design_is_refused_by_the_check():
    with pytest.raises(InputError, match="unknown filter design 'butter'") as err:
        w.tolerance_check("Wk", 400.0, design="butter")
    assert err.value.key == "design"


@pytest.mark.parametrize("fs", [0.8, 1.0, 1.6, 3.0, 10.0])
def test_wf_is_within_table_5_at_its_own_low_rates(fs):
    # Wf (motion sickness, 0.08-0.63 Hz) is accepted from 0.8 Hz: fs/2 ≥ ft3 = 10^-0.4 Hz
    check = w.tolerance_check("Wf", fs)
    assert check["ok"] and check["covered"], check
    low, high = check["central"]
    assert -0.11 <= low and high <= 0.12


def test_a_rate_whose_half_is_ft3_covers_the_central_region():
    # condition 1 of comfort.md: fs/2 ≥ ft3; at fs = 2·10^1.8 Hz exactly, fs/2 = ft3
    fs = 2 * 10**1.8
    assert w.tolerance_check("Wk", fs, points=300)["covered"] is True
    assert w.tolerance_check("Wk", fs * (1 - 1e-12), points=300)["covered"] is False
