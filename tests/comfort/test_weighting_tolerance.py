"""ISO 8041-1 weightings: the tolerance check against Table 4 and Table 5 written out here
(comfort.md §2.4), on filters planted inside and outside the bands; minimum rates against
their closed form or the scan they came from; the analog factors' asymptotes."""

import math

import numpy as np
import pytest
from scipy import signal

from railride.comfort import weighting as w
from railride.comfort import weighting_design
from railride.errors import InputError

FS = 200.0
# ISO 8041-1 Table 4, whole-body: ft1..ft4 = 10^-0.6, 10^-0.2, 10^1.8, 10^2.2 Hz
FT_WHOLE_BODY = (0.2511886, 0.6309573, 63.09573, 158.4893)
FT_WF = (0.05011872, 0.1258925, 0.3981072, 1.0)  # 10^-1.3, 10^-0.9, 10^-0.4, 10^0


def planted(monkeypatch, deviation, name="Wk", fs=FS):
    """tolerance_check of the real digital filter against a reference planted so that the
    relative deviation |H_digital|/reference − 1 is exactly `deviation(f)`."""

    def reference(key, f, variant="iso8041"):
        _, h = signal.sosfreqz(w.digital_sos(key, fs, variant), worN=f, fs=fs)
        return np.abs(h) / (1.0 + deviation(np.asarray(f)))

    monkeypatch.setattr(weighting_design, "weighting_factor", reference)
    return w.tolerance_check(name, fs, points=600)


def in_band(f, lo, hi, value):
    return np.where((f >= lo) & (f <= hi), value, 0.0)


# Table 5: central +12 % / −11 %, skirts +26 % / −21 %, tails +26 % / −100 %.
@pytest.mark.parametrize(
    "value,ok", [(0.119, True), (0.121, False), (-0.109, True), (-0.111, False)]
)
def test_central_region_tolerance(monkeypatch, value, ok):
    ft2, ft3 = FT_WHOLE_BODY[1], FT_WHOLE_BODY[2]
    check = planted(monkeypatch, lambda f: in_band(f, 1.0, 10.0, value))
    assert check["ok"] is ok
    assert check["central"] == pytest.approx((min(value, 0.0), max(value, 0.0)), abs=1e-9)
    assert check["skirts"] == pytest.approx((0.0, 0.0), abs=1e-9)
    # just outside the central region the skirt tolerance applies
    skirt = planted(monkeypatch, lambda f: in_band(f, ft2 * 0.95, ft2 * 0.999, 0.2))
    assert skirt["ok"] and skirt["skirts"][1] == pytest.approx(0.2)
    skirt = planted(monkeypatch, lambda f: in_band(f, ft3 * 1.001, ft3 * 1.05, 0.2))
    assert skirt["ok"] and skirt["skirts"][1] == pytest.approx(0.2)
    # the whole central region counts, from ft2 to ft3
    edge = planted(monkeypatch, lambda f: in_band(f, ft2 * 1.001, ft2 * 1.05, 0.121))
    assert not edge["ok"]
    edge = planted(monkeypatch, lambda f: in_band(f, ft3 * 0.95, ft3 * 0.999, 0.121))
    assert not edge["ok"]


@pytest.mark.parametrize("value,ok", [(0.25, True), (0.27, False), (-0.20, True), (-0.22, False)])
def test_skirt_tolerance_on_both_sides_of_the_central_region(monkeypatch, value, ok):
    ft1, ft2, ft3 = FT_WHOLE_BODY[:3]
    low = planted(monkeypatch, lambda f: in_band(f, ft1 * 1.01, ft2 * 0.99, value))
    assert low["ok"] is ok
    assert low["central"] == pytest.approx((0.0, 0.0), abs=1e-9)
    assert low["skirts"] == pytest.approx((min(value, 0.0), max(value, 0.0)), abs=1e-9)
    high = planted(monkeypatch, lambda f: in_band(f, ft3 * 1.01, 99.0, value))
    assert high["ok"] is ok


@pytest.mark.parametrize("value,ok", [(-0.99, True), (0.25, True), (0.27, False)])
def test_tail_tolerance(monkeypatch, value, ok):
    ft1 = FT_WHOLE_BODY[0]
    check = planted(monkeypatch, lambda f: in_band(f, 0.0, ft1 * 1.000001, value))  # ft1: tail
    assert check["ok"] is ok
    assert check["tails"] == pytest.approx((value, value), abs=1e-9)  # all of it planted
    assert check["skirts"] == pytest.approx((0.0, 0.0), abs=1e-9)


def test_upper_tail_exists_only_above_ft4(monkeypatch):
    # at 200 Hz fs/2 = 100 Hz < ft4: no upper tail; at 400 Hz the band above 158.5 Hz is tail
    check = planted(monkeypatch, lambda f: in_band(f, 160.0, 200.0, -0.5), fs=400.0)
    assert check["ok"] and check["tails"][0] == pytest.approx(-0.5)
    check = planted(monkeypatch, lambda f: in_band(f, 150.0, 157.0, -0.5), fs=400.0)
    assert not check["ok"] and check["skirts"][0] == pytest.approx(-0.5)


def test_wf_has_its_own_transition_frequencies(monkeypatch):
    ft1, ft2, ft3, _ = FT_WF
    check = planted(monkeypatch, lambda f: in_band(f, ft2 * 1.01, ft3 * 0.99, 0.2), "Wf", 10.0)
    assert not check["ok"] and check["central"][1] == pytest.approx(0.2)
    check = planted(monkeypatch, lambda f: in_band(f, ft1 * 1.01, ft2 * 0.99, 0.2), "Wf", 10.0)
    assert check["ok"] and check["skirts"][1] == pytest.approx(0.2)


def test_transition_frequencies_are_table_4():
    for name in ("Wk", "Wd", "Wc", "We", "Wj", "Wb"):
        np.testing.assert_allclose(w.TRANSITION_FREQUENCIES[name], FT_WHOLE_BODY, rtol=2e-6)
    np.testing.assert_allclose(w.TRANSITION_FREQUENCIES["Wf"], FT_WF, rtol=2e-6)


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wc", "We", "Wj", "Wb", "Wf"])
def test_matched_minimum_rate_is_twice_ft3_rounded_up(name):
    # the matched design is accepted once fs/2 reaches ft3: 2·10^1.8 = 126.2 -> 127 Hz,
    # 2·10^-0.4 = 0.796 -> 0.8 Hz (rounded up to the next whole Hz / 0.1 Hz)
    ft3 = FT_WF[2] if name == "Wf" else FT_WHOLE_BODY[2]
    step = 0.1 if name == "Wf" else 1.0
    assert w.minimum_rate(name) == pytest.approx(math.ceil(2 * ft3 / step) * step)
    below = w.minimum_rate(name) - step
    assert not w.tolerance_check(name, below)["covered"]


@pytest.mark.parametrize(
    "name,below",
    [
        ("Wk", 0.01),
        ("Wd", 0.005),
        ("Wc", 0.005),
        ("We", 0.005),
        ("Wj", 0.005),
        ("Wb", 0.01),
        ("Wf", 0.03),
    ],
)
def test_bilinear_minimum_rate_is_the_scanned_threshold(name, below):
    # MINIMUM_RATE["bilinear"] is the lowest rate of a scan at which the plain (pre-warped)
    # bilinear design is within tolerance, rounded up: accepted there, refused a little lower
    lowest = w.minimum_rate(name, "bilinear")
    assert w.tolerance_check(name, lowest, design="bilinear")["ok"]
    assert not w.tolerance_check(name, lowest * (1 - below), design="bilinear")["ok"]
    w.digital_sos(name, lowest, design="bilinear")
    with pytest.raises(InputError, match="at least"):
        w.digital_sos(name, lowest * 0.999, design="bilinear")
    # and the bilinear design needs far more than the matched one (comfort.md §2.4)
    assert lowest > 5 * w.minimum_rate(name)


def test_unknown_design_and_bad_rates():
    with pytest.raises(InputError, match="unknown filter design"):
        w.minimum_rate("Wk", "butter")
    for bad in (0.0, -200.0, float("nan"), float("inf")):
        with pytest.raises(InputError, match="positive") as err:
            w.digital_sos("Wk", bad)
        assert err.value.key == "fs"


def test_wd_asymptotes_from_the_stage_formula():
    # Wd (f1 0.4, f2 100, f3 = f4 = 2 Hz, Q4 0.63, K 1): between the band limits it is the
    # a–v transition; far above f4 and below f2 the factor → (1/(2πf/ω3))·(ω4/(2πf))²·(2πf/ω4)…
    # i.e. |H| ≈ f4²/(f3·f) = 2/f; at 20 Hz: 0.1 within the f2 roll-off's 4 %.
    assert float(w.weighting_factor("Wd", 20.0)) == pytest.approx(0.1, rel=0.04)
    # far below f1 the Butterworth high-pass gives (f/f1)²: at 0.04 Hz, 0.01
    assert float(w.weighting_factor("Wd", 0.04)) == pytest.approx(0.01, rel=0.02)
    # far above f2 the low-pass adds (f2/f)²: at 1000 Hz, 2/1000·(100/1000)² = 2e-5
    assert float(w.weighting_factor("Wd", 1000.0)) == pytest.approx(2e-5, rel=0.03)


def test_wb_upward_step_and_gain():
    # Wb: K = 1.024 with (ω5/ω6)² = (2.5/4)² → high-frequency plateau of the step stage
    # 1.024 · 1 (the step tends to 1 above f6) times the a–v transition; below f5 the step
    # stage tends to (f5/f6)², so the mid-band ratio is K·(2.5/4)² = 0.4 (comfort.md §2.2)
    assert float(w.weighting_factor("Wb", 1.0)) == pytest.approx(0.4, rel=0.05)


def test_canonical_names_and_parameter_sources():
    assert w.canonical_name(" wb ") == "Wb" and w.canonical_name("WK") == "Wk"
    assert w.parameters("Wb", "en12299-coded").q4 == 0.63
    assert w.parameters("Wd", "en12299-coded") is w.WEIGHTINGS["Wd"]
    assert "ISO 8041-1:2017 Table 3" in w.parameters("Wk").source


def test_filter_object_and_empty_chunks():
    filt = w.WeightingFilter("wk", FS)
    assert filt.name == "Wk" and filt.fs == FS and filt.variant == "iso8041"
    assert filt.process([]).size == 0
    first = filt.process(np.ones(10))
    np.testing.assert_allclose(first, 0.0, atol=1e-12)  # a constant start: no transient
    with pytest.raises(InputError, match="1-D") as err:
        w.apply_weighting(np.zeros((2, 5)), FS, "Wk")
    assert err.value.key == "x"


def test_fft_method_is_linear_zero_state_with_padding():
    # an impulse in the middle: circular and padded agree away from the ends, and the padded
    # form puts nothing before the impulse beyond the filter's non-causal leak (< 1e-3 peak)
    x = np.zeros(4000)
    x[2000] = 1.0
    circ = w.apply_weighting(x, FS, "Wd", method="fft")
    padded = w.apply_weighting(x, FS, "Wd", method="fft", pad=True)
    assert circ.size == padded.size == x.size
    np.testing.assert_allclose(padded[1500:2500], circ[1500:2500], atol=1e-6)
    assert np.abs(padded[:1000]).max() < 1e-3 * np.abs(padded).max()
    # white input: the weighted energy equals Σ|H|² over the FFT grid (Parseval)
    f = np.fft.rfftfreq(x.size, 1 / FS)[1:]
    h2 = np.abs(w.analog_response("Wd", f)) ** 2
    energy = (2 * h2.sum() - h2[-1]) / x.size
    assert np.sum(circ**2) == pytest.approx(energy, rel=1e-9)
    # and the causal IIR filter passes the same energy within a few per cent
    iir = w.apply_weighting(x, FS, "Wd")
    assert np.sum(iir**2) == pytest.approx(energy, rel=0.05)


def wb_factor(f, q4, q5, q6):
    """|Wb(j2πf)| from the ISO 8041-1 stage formula (comfort.md §2.1) written out here:
    f1 0.4, f2 100, f3 = f4 16, f5 2.5, f6 4 Hz, K = 1.024, with the given quality factors."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    w1, w2, w4, w5, w6 = (2 * np.pi * x for x in (0.4, 100.0, 16.0, 2.5, 4.0))
    q = 1 / np.sqrt(2)
    h = 1 / (1 + w1 / (q * s) + (w1 / s) ** 2) / (1 + s / (q * w2) + (s / w2) ** 2)
    h = h * (1 + s / w4) / (1 + s / (q4 * w4) + (s / w4) ** 2)
    h = h * (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2)
    return np.abs(1.024 * h * (w5 / w6) ** 2)


def test_the_en12299_coded_variant_reaches_every_form():
    # Q4 0.63, Q5 0.80, Q6 0.80 (comfort.md §2.3) against 0.55, 0.90, 0.95 (ISO 8041-1)
    f = np.array([2.0, 8.0, 16.0, 20.0])
    np.testing.assert_allclose(
        w.weighting_factor("Wb", f), wb_factor(f, 0.55, 0.90, 0.95), rtol=1e-12
    )
    np.testing.assert_allclose(
        w.weighting_factor("Wb", f, "en12299-coded"), wb_factor(f, 0.63, 0.80, 0.80), rtol=1e-12
    )
    b, a = w.analog_ba("Wb", "en12299-coded")
    _, h = signal.freqs(b, a, worN=2 * np.pi * f)
    np.testing.assert_allclose(np.abs(h), wb_factor(f, 0.63, 0.80, 0.80), rtol=1e-6)
    z, p, _ = w.analog_zpk("Wb")
    assert z.dtype == complex and p.dtype == complex
    # a 16 Hz sine at 400 Hz, weighted both ways by both methods
    fs = 400.0
    t = np.arange(int(50 * fs)) / fs
    x = np.sin(2 * np.pi * 16.0 * t)
    for method, rel in (("fft", 1e-9), ("iir", 5e-3)):
        for variant, qs in (("iso8041", (0.55, 0.90, 0.95)), ("en12299-coded", (0.63, 0.80, 0.80))):
            y = w.apply_weighting(x, fs, "Wb", variant, method=method)[int(10 * fs) :]
            assert np.sqrt(np.mean(y**2)) == pytest.approx(
                wb_factor(16.0, *qs) / np.sqrt(2), rel=rel
            )


def test_filter_object_takes_the_design():
    fs = 900.0
    bilinear = w.WeightingFilter("Wk", fs, design="bilinear")
    np.testing.assert_array_equal(bilinear.sos, w.digital_sos("Wk", fs, design="bilinear"))
    assert not np.allclose(bilinear.sos, w.WeightingFilter("Wk", fs).sos)


def test_unknown_method_names_its_key():
    with pytest.raises(InputError, match="unknown method 'spline'; expected 'iir' or 'fft'") as err:
        w.apply_weighting(np.zeros(1000), FS, "Wb", method="spline")
    assert err.value.key == "method"


def test_padded_fft_is_zero_state_and_odd_lengths_keep_their_energy():
    # an impulse near the end: the circular form wraps its response to the start of the
    # record, the padded (zero-state) form leaves the start at rest
    x = np.zeros(4000)
    x[3990] = 1.0
    circ = w.apply_weighting(x, FS, "Wd", method="fft")
    padded = w.apply_weighting(x, FS, "Wd", method="fft", pad=True)
    assert np.abs(circ[:100]).max() > 1e-3
    assert np.abs(padded[:100]).max() < 1e-4 * np.abs(circ[:100]).max()
    # odd length (999 = 27·37): Parseval with every bin a full complex pair
    n = 999
    x = np.zeros(n)
    x[400] = 1.0
    y = w.apply_weighting(x, FS, "Wd", method="fft")
    assert y.size == n
    f = np.fft.rfftfreq(n, 1 / FS)[1:]
    energy = 2 * np.sum(np.abs(w.analog_response("Wd", f)) ** 2) / n
    assert np.sum(y**2) == pytest.approx(energy, rel=1e-9)


def test_refusals_name_their_keys():
    with pytest.raises(InputError) as err:
        w.minimum_rate("Wk", "butter")
    assert err.value.key == "design"
    with pytest.raises(InputError) as err:
        w.digital_sos("Wb", 100.0)
    assert err.value.key == "fs"
    assert err.value.message == (
        "Wb (matched) needs a sampling rate of at least 127 Hz to stay within the "
        "ISO 8041-1 tolerances; got 100 Hz"
    )


def test_analog_zeros_and_poles_are_complex_arrays():
    # the high-pass zeros at s = 0 are real numbers; scipy's zpk form expects complex arrays
    for name in ("Wd", "Wk", "Wf"):
        zeros, poles, gain = w.analog_zpk(name)
        assert zeros.dtype == poles.dtype == np.complex128 and isinstance(gain, float)


@pytest.mark.parametrize("method", ["iir", "fft"])
def test_single_precision_records_are_weighted_in_double(method):
    # a float32 record (e.g. from a recorder) is weighted as the same values in float64
    rng = np.random.default_rng(3)
    x32 = rng.standard_normal(1000).astype(np.float32)
    y32 = w.apply_weighting(x32, 200.0, "Wb", method=method)
    y64 = w.apply_weighting(x32.astype(np.float64), 200.0, "Wb", method=method)
    assert y32.dtype == np.float64
    np.testing.assert_allclose(y32, y64, rtol=0, atol=1e-13)


def test_variant_refusals_name_the_variant_key():
    with pytest.raises(InputError) as err:
        w.parameters("Wb", "din")
    assert err.value.key == "variant"
    assert err.value.message == (
        "unknown weighting variant 'din'; expected one of ('iso8041', 'en12299-coded')"
    )
    with pytest.raises(InputError) as err:
        w.parameters("Wk", "en12299-coded")
    assert err.value.key == "variant"


def test_unknown_weighting_names_the_weighting_key():
    with pytest.raises(InputError) as err:
        w.parameters("Wz")
    assert err.value.key == "weighting"
