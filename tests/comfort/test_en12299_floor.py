"""`floor_comfort` (each record weighted once, squares summed once per step) gives what
the functions it replaces give one by one — `apply_weighting`, then the rms, each trailing
window's rms (Cc), each 5 s block's rms and `n_mv` — on random records, to 1e-12."""

import math

import numpy as np
import pytest

from railride.comfort import en12299
from railride.comfort.weighting import apply_weighting
from railride.errors import InputError

RTOL = 1e-12


def one_by_one(records, fs, variant, method):
    """The chain as it was: weight each axis, then every quantity from the samples."""
    m, k = round(5 * fs), round(fs)
    a_w, cc, blocks = {}, {}, {}
    for axis, x in records.items():
        w = apply_weighting(
            x, fs, en12299.FLOOR_WEIGHTING[axis], variant if axis == "z" else "iso8041", method
        )
        a_w[axis] = math.sqrt(np.mean(w * w))
        windows = np.lib.stride_tricks.sliding_window_view(w * w, m)[::k]  # ends m, m+k, …
        cc[axis] = np.sqrt(windows.mean(axis=1))
        n = w.size // m
        blocks[axis] = np.sqrt(np.mean(w[: n * m].reshape(n, m) ** 2, axis=1))
    times = np.arange(m, next(iter(records.values())).size + 1, k) / fs
    return a_w, times, cc, blocks, en12299.n_mv(*blocks.values(), zone_blocks=None)


@pytest.mark.parametrize(
    "fs,seconds",
    [
        (200.0, 63.7),  # whole 1 s steps, a partial step and a partial block at the end
        (250.0, 30.0),
        (127.3, 41.1),  # 5 s = 637 samples, 1 s = 127: windows of no whole steps
        (1000.0, 12.0),
    ],
)
@pytest.mark.parametrize("variant,method", [("iso8041", "iir"), ("en12299-coded", "fft")])
def test_floor_comfort_equals_the_chain_one_by_one(fs, seconds, variant, method):
    rng = np.random.default_rng(int(fs * seconds))
    n = int(seconds * fs)
    records = {axis: rng.standard_normal(n) * 0.3 for axis in "xyz"}
    records["z"] += 9.81  # gravity: the filter starts in its steady state
    got = en12299.floor_comfort(*records.values(), fs, variant, method, zone_blocks=None)
    a_w, times, cc, blocks, index = one_by_one(records, fs, variant, method)
    np.testing.assert_array_equal(got.cc_t, times)
    for axis in "xyz":
        assert got.a_w[axis] == pytest.approx(a_w[axis], rel=RTOL, abs=0)
        np.testing.assert_allclose(got.cc[axis], cc[axis], rtol=RTOL, atol=0)
        np.testing.assert_allclose(got.blocks[axis], blocks[axis], rtol=RTOL, atol=0)
    np.testing.assert_allclose(got.n_mv.values, index.values, rtol=RTOL, atol=0)
    assert got.n_mv.blocks_unused == index.blocks_unused == 0


def test_mean_comfort_is_the_floor_comfort_index_by_its_name():
    rng = np.random.default_rng(5)
    records = [rng.standard_normal(int(310 * 200.0)) * 0.2 for _ in "xyz"]
    index = en12299.mean_comfort(*records, 200.0)
    blocks = [
        en12299.block_rms(apply_weighting(x, 200.0, en12299.FLOOR_WEIGHTING[a]), 200.0)
        for a, x in zip("xyz", records, strict=True)
    ]
    assert index.name == "N_MV (Wb iso8041)"
    np.testing.assert_allclose(index.values, en12299.n_mv(*blocks).values, rtol=RTOL, atol=0)
    assert index.blocks_unused == 2  # 62 blocks: one zone of 60


@pytest.mark.parametrize("where", [0, 4321, 5999])  # first sample, inside, the partial step
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("method", ["iir", "fft"])
def test_a_non_finite_sample_anywhere_is_refused_naming_its_axis(where, bad, method):
    records = [np.ones(6000) * 0.1 for _ in "xyz"]  # 30 s at 200 Hz
    records[1][where] = bad
    with pytest.raises(InputError) as caught:
        en12299.floor_comfort(*records, 200.0, method=method)
    assert str(caught.value) == "ay: expected a non-empty 1-D record of finite values"


def test_records_of_other_lengths_shapes_or_too_short_are_refused():
    ones = np.ones(2000)
    cases = [
        ((ones, ones, ones[:-1]), "a: the three records differ in length: "),
        ((ones, ones.reshape(2, -1), ones), "ay: expected a non-empty 1-D record"),
        ((ones[:999], ones[:999], ones[:999]), "ax: record of 999 samples is shorter than one"),
    ]
    for records, text in cases:
        with pytest.raises(InputError) as caught:
            en12299.floor_comfort(*records, 200.0)
        assert str(caught.value).startswith(text)
