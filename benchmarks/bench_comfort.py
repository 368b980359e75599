"""Benchmark: the ISO 2631 / EN 12299 chain and Sperling's per-line Wz against their peers.

Chain: weighted rms a_w, Cc and N_MV over one hour of 3-axis floor data at 200 Hz, by
railride (`en12299.floor_comfort`: matched ISO 8041 weightings, squares summed once per
1 s step) against

- the vectorised `scipy.signal.sosfilt` + block route a user would write: x and y
  filtered together (both Wd), z alone, squares summed per 1 s block, Cc and the 5 s rms
  from those sums; once with bilinear sections (`bilinear_zpk`: at 200 Hz outside the
  ISO 8041-1 tolerance, which bilinear filters meet only from 890 Hz; printed from
  `weighting.tolerance_check`), once with railride's own sections (same accuracy);
- the naive route (analog polynomial through `bilinear` + `lfilter` per axis, a Python
  loop over the windows).

Sperling: `wz_lines_weighted` on 10 s records (1 kHz, and 200 Hz as a recording's
records) against a direct FFT route (rfft, |X|·2/n, eq. 18 written out, the 10th-power
sum). Every figure is the least process CPU time of interleaved repeats (the routes take
turns, so they share the machine's load); ratios > 1 mean railride is faster.
Run: .venv/bin/python benchmarks/bench_comfort.py
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import numpy as np
from scipy import signal

from railride.comfort import en12299, sperling
from railride.comfort.weighting import analog_ba, analog_zpk, digital_sos, tolerance_check

FS = 200.0
N = int(3600 * FS)
WINDOW, STEP = int(5 * FS), int(FS)


def railride_chain(data: dict[str, np.ndarray]) -> float:
    result = en12299.floor_comfort(data["x"], data["y"], data["z"], FS)
    return _total(result.a_w.values(), [c.max() for c in result.cc.values()], result.n_mv)


def _total(a_w, cc_max, index: en12299.ComfortIndex) -> float:
    return float(sum(a_w) + sum(cc_max) + index.values[0])


def bilinear_sos(name: str) -> np.ndarray:
    return signal.zpk2sos(*signal.bilinear_zpk(*analog_zpk(name), fs=FS))


def own_sos(name: str) -> np.ndarray:
    return digital_sos(name, FS)


def sosfilt_route(data: dict[str, np.ndarray], design: Callable[[str], np.ndarray]) -> float:
    a_w, cc_max, blocks = [], [], []
    for axes, name in (("xy", "Wd"), ("z", "Wb")):
        sos = design(name)
        x = np.vstack([data[a] for a in axes])
        zi = signal.sosfilt_zi(sos)[:, None, :] * x[None, :, :1]  # steady state at sample 0
        y = signal.sosfilt(sos, x, axis=-1, zi=zi)[0]
        seconds = y[:, : (N // STEP) * STEP].reshape(len(axes), -1, STEP)
        per_s = np.einsum("ijk,ijk->ij", seconds, seconds)
        a_w.extend(np.sqrt(per_s.sum(axis=1) / N))
        window = np.lib.stride_tricks.sliding_window_view(per_s, WINDOW // STEP, axis=1)
        cc_max.extend(np.sqrt(window.sum(axis=2) / WINDOW).max(axis=1))
        r = WINDOW // STEP
        blocks.extend(
            np.sqrt(per_s[:, : (N // WINDOW) * r].reshape(len(axes), -1, r).sum(2) / WINDOW)
        )
    return _total(a_w, cc_max, en12299.n_mv(*blocks))


def naive_route(data: dict[str, np.ndarray]) -> float:
    total = 0.0
    weighted = {}
    for axis, x in data.items():
        b, a = analog_ba(en12299.FLOOR_WEIGHTING[axis])
        bz, az = signal.bilinear(b, a, fs=FS)
        weighted[axis] = signal.lfilter(bz, az, x)
        total += float(np.sqrt(np.mean(weighted[axis] ** 2)))
        w = weighted[axis]
        total += max(np.sqrt(np.mean(w[e - WINDOW : e] ** 2)) for e in range(WINDOW, N + 1, STEP))
    p95 = []
    for axis in "xyz":
        a = weighted[axis]
        blocks = [
            np.sqrt(np.mean(a[i : i + WINDOW] ** 2)) for i in range(0, N - WINDOW + 1, WINDOW)
        ]
        p95.append(np.percentile(blocks[:60], 95))
    return total + 6.0 * float(np.sqrt(np.sum(np.square(p95))))


def direct_fft_wz(a: np.ndarray, fs: float) -> float:
    """Seed 001 eqs. (16)-(18) over 0-25 Hz, straight from the FFT."""
    n = a.size
    amplitude = np.abs(np.fft.rfft(a)) * (2.0 / n)
    amplitude[0] /= 2.0
    if n % 2 == 0:
        amplitude[-1] /= 2.0
    f = np.fft.rfftfreq(n, 1.0 / fs)
    keep = f <= 25.0
    f, amplitude = f[keep], amplitude[keep]
    b2 = sperling.K_VERTICAL**2 * (
        (1.911 * f**2 + (0.25 * f**2) ** 2)
        / ((1.0 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2)
    )
    return float(np.sum(((100.0 * amplitude) ** 2 * b2) ** (10.0 / 6.67)) ** 0.1)


def least_cpu(routes: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """Least process CPU time (s) of each route over ``repeat`` rounds, the routes in turn."""
    best = dict.fromkeys(routes, float("inf"))
    for _ in range(repeat):
        for name, fn in routes.items():
            t0 = time.process_time()
            fn()
            best[name] = min(best[name], time.process_time() - t0)
    return best


def chain(data: dict[str, np.ndarray]) -> None:
    samples = 3 * N
    values = {
        "railride": railride_chain(data),
        "own": sosfilt_route(data, own_sos),
        "bilinear": sosfilt_route(data, bilinear_sos),
    }
    t = least_cpu(
        {
            "railride": lambda: railride_chain(data),
            "own": lambda: sosfilt_route(data, own_sos),
            "bilinear": lambda: sosfilt_route(data, bilinear_sos),
            "naive": lambda: naive_route(data),
        },
        repeat=7,
    )
    print(f"chain: a_w + Cc + N_MV, one hour, 3 axes, {FS:g} Hz ({samples} samples)")
    print(
        f"  railride floor_comfort      {t['railride'] * 1e3:6.1f} ms  "
        f"{samples / t['railride']:.3g} samples/s (target 1e7)"
    )
    for key, label in (("own", "railride's sections"), ("bilinear", "bilinear sections")):
        print(
            f"  sosfilt + blocks, {label:20s} {t[key] * 1e3:6.1f} ms  "
            f"railride {t[key] / t['railride']:.2f}x (target >= 1.0x); "
            f"result differs by {abs(values[key] / values['railride'] - 1):.1e}"
        )
    print(
        f"  naive bilinear + lfilter + loops    {t['naive'] * 1e3:6.1f} ms  "
        f"railride {t['naive'] / t['railride']:.2f}x"
    )
    for name in ("Wd", "Wb"):
        check = {d: tolerance_check(name, FS, design=d)["ok"] for d in ("matched", "bilinear")}
        print(
            f"  {name} at {FS:g} Hz within ISO 8041-1 tolerance: matched {check['matched']}, "
            f"bilinear {check['bilinear']} (bilinear needs >= 890 Hz)"
        )


def sperling_lines() -> None:
    rng = np.random.default_rng(1)
    for fs, n, count in ((1000.0, 10001, 20), (FS, 2000, 360)):
        records = [rng.standard_normal(n) for _ in range(count)]
        gap = max(
            abs(sperling.wz_lines_weighted(a, fs).wz / direct_fft_wz(a, fs) - 1) for a in records
        )
        t = least_cpu(
            {
                "railride": lambda fs=fs, records=records: [
                    sperling.wz_lines_weighted(a, fs) for a in records
                ],
                "direct": lambda fs=fs, records=records: [direct_fft_wz(a, fs) for a in records],
            },
            repeat=15,
        )
        print(
            f"Sperling per line, {count} records of {n / fs:g} s at {fs:g} Hz: railride "
            f"{t['railride'] / count * 1e6:.0f} us, direct FFT {t['direct'] / count * 1e6:.0f} us "
            f"per record: railride {t['direct'] / t['railride']:.2f}x (target >= 1.0x); "
            f"Wz differs by {gap:.1e}"
        )


def cc_routes(a: np.ndarray) -> None:
    t = least_cpu(
        {
            "steps": lambda: en12299.continuous_comfort(a, FS),
            "cumulative": lambda: cumulative_cc(a),
        },
        repeat=7,
    )
    print(
        f"Cc of one axis: per-step sums {t['steps'] * 1e3:.1f} ms, cumulative sum over every "
        f"sample (the route before) {t['cumulative'] * 1e3:.1f} ms "
        f"({t['cumulative'] / t['steps']:.1f}x)"
    )


def cumulative_cc(a: np.ndarray) -> np.ndarray:
    """Cc by the cumulative sum of a² over the whole record, differenced per window."""
    c = np.concatenate(([0.0], np.cumsum(a * a)))
    ends = np.arange(WINDOW, a.size + 1, STEP)
    return np.sqrt(np.maximum(c[ends] - c[ends - WINDOW], 0.0) / WINDOW)


def main() -> None:
    print(f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    rng = np.random.default_rng(0)
    data = {axis: rng.standard_normal(N) * 0.2 for axis in "xyz"}
    data["z"] += 9.81
    chain(data)
    sperling_lines()
    cc_routes(data["x"])
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
