"""The per-line Wz forms give what they gave before they squared only the lines kept:
the previous code, written out here from the FFT, on random records of every parity,
window and band edge (to 1e-12 relative)."""

import numpy as np
import pytest
from scipy import signal

from railride.comfort import sperling
from railride.errors import InputError

RTOL = 1e-12


def previous_spectrum(a, fs, window):
    """|FFT(a·w)|·2/Σw, DC and Nyquist not doubled: the amplitude spectrum as it was."""
    w = signal.get_window(window, a.size, fftbins=True)
    amplitude = np.abs(np.fft.rfft(a * w)) / w.sum()
    amplitude[1:] *= 2.0
    if a.size % 2 == 0:
        amplitude[-1] /= 2.0
    return np.fft.rfftfreq(a.size, 1.0 / fs), amplitude


def eq18(f, k):
    """Seed 001 eq. (18), written as the paper prints it."""
    return k * np.sqrt(
        (1.911 * f**2 + (0.25 * f**2) ** 2)
        / ((1.0 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2)
    )


def previous_weighted(a, fs, k, band, window):
    f, amplitude = previous_spectrum(a, fs, window)
    keep = (f >= band[0]) & (f <= band[1])
    wi = ((100.0 * amplitude[keep]) ** 2 * eq18(f[keep], k) ** 2) ** (1.0 / 6.67)
    return float(np.sum(wi**10) ** 0.1)


def previous_original(a, fs, direction, band, window):
    f, amplitude = previous_spectrum(a, fs, window)
    keep = (f >= band[0]) & (f <= band[1]) & (f > 0.0)
    ratio = (100.0 * amplitude[keep]) ** 3 * sperling.correction_f(f[keep], direction) / f[keep]
    return float(np.sum((0.896 * ratio**0.1) ** 10) ** 0.1)


RECORDS = [  # (samples, rate Hz): even and odd lengths, line spacings that are not round
    (2000, 200.0),
    (2001, 200.0),
    (10001, 1000.0),
    (4096, 333.3),
]
BANDS = [(0.0, 25.0), (0.5, 40.0), (2.0, 25.0), (0.0, 1.0e6), (0.3, 0.31)]


@pytest.mark.parametrize("n,fs", RECORDS)
@pytest.mark.parametrize("window", ["boxcar", "hann"])
@pytest.mark.parametrize("band", BANDS)
def test_per_line_forms_equal_the_previous_code(n, fs, window, band):
    a = np.random.default_rng(n).standard_normal(n) * 0.3 + 0.05  # a mean: the 0 Hz line
    for direction, k in (("vertical", 0.588), ("lateral", 0.737)):
        got = sperling.wz_lines_weighted(a, fs, direction, band=band, window=window).wz
        assert got == pytest.approx(previous_weighted(a, fs, k, band, window), rel=RTOL, abs=0)
        got = sperling.wz_lines_original(a, fs, direction, band=band, window=window).wz
        want = previous_original(a, fs, direction, band, window)
        assert got == pytest.approx(want, rel=RTOL, abs=0)


@pytest.mark.parametrize("n,fs", RECORDS)
@pytest.mark.parametrize("window", ["boxcar", "hann"])
def test_amplitude_spectrum_and_weighting_b_equal_the_previous_code(n, fs, window):
    a = np.random.default_rng(7).standard_normal(n)
    f, amplitude = sperling.amplitude_spectrum(a, fs, window)
    f0, amplitude0 = previous_spectrum(a, fs, window)
    np.testing.assert_array_equal(f, f0)
    np.testing.assert_allclose(amplitude, amplitude0, rtol=RTOL, atol=0)
    np.testing.assert_allclose(sperling.weighting_b(f), eq18(f, 0.588), rtol=RTOL, atol=0)


def test_band_edges_on_lines_are_kept_and_the_nyquist_line_is_not_doubled():
    """A 0.1 Hz spacing puts lines on 2.0 and 25.0 Hz exactly: both are kept (closed band).
    A sine on the Nyquist line of an even record has |X| = n·A, so its peak amplitude is
    A only if that line is not doubled."""
    fs, n = 200.0, 2000
    t = np.arange(n) / fs
    on_edges = 0.1 * np.sin(2 * np.pi * 2.0 * t) + 0.1 * np.sin(2 * np.pi * 25.0 * t)
    one = sperling.wz_lines_weighted(0.1 * np.sin(2 * np.pi * 2.0 * t), fs, band=(2.0, 25.0))
    both = sperling.wz_lines_weighted(on_edges, fs, band=(2.0, 25.0)).wz
    w2, w25 = [(100 * 0.1 * eq18(np.array(f), 0.588)) ** (2 / 6.67) for f in (2.0, 25.0)]
    assert one.wz == pytest.approx(w2, rel=1e-9)
    assert both == pytest.approx((w2**10 + w25**10) ** 0.1, rel=1e-9)
    nyquist = 0.2 * np.cos(np.pi * np.arange(n))  # +A, −A, …: the line at fs/2
    got = sperling.wz_lines_weighted(nyquist, fs, band=(99.0, 100.0)).wz
    assert got == pytest.approx((100 * 0.2 * eq18(np.array(100.0), 0.588)) ** (2 / 6.67), rel=1e-9)


def test_a_band_without_lines_gives_zero_and_a_bad_band_or_direction_is_refused():
    a = np.random.default_rng(1).standard_normal(2000)
    assert sperling.wz_lines_weighted(a, 200.0, band=(0.31, 0.39)).wz == 0.0
    assert sperling.wz_lines_original(a, 200.0, band=(0.0, 0.05)).wz == 0.0  # the 0 Hz line only
    for call, text in (
        (lambda: sperling.wz_lines_weighted(a, 200.0, band=(25.0, 2.0)), "band: band must be"),
        (lambda: sperling.wz_lines_original(a, 200.0, band=(-1.0, 2.0)), "band: band must be"),
        (lambda: sperling.wz_integral(a, 200.0, "x"), "direction: direction must be"),
        (lambda: sperling.weighting_b(1.0, "roll"), "direction: direction must be"),
    ):
        with pytest.raises(InputError) as caught:
            call()
        assert str(caught.value).startswith(text)
