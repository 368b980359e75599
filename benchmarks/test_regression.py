"""Benchmark regression check (issue 24.6): the figures the README's benchmark table states,
as pytest-benchmark functions, run on demand — not part of the test suite (`testpaths` is
tests/) — with their history stored in benchmarks/history/. Run (the ``bench`` extra):

    PYTHONPATH=src .venv/bin/python -m pytest benchmarks/test_regression.py \\
        --benchmark-timer=time.process_time --benchmark-storage=benchmarks/history \\
        --benchmark-autosave --benchmark-compare --benchmark-compare-fail=min:50%

Process CPU time (steadier than wall time on a shared machine). ``--benchmark-compare``
sets the run beside the latest stored one; ``--benchmark-compare-fail`` fails a benchmark
whose least time grew by more than 50 % (a loaded machine's spread is tens of per cent:
docs/testing.md § Benchmark history). Each function runs what its benchmarks/ script
measures, without the peers (RK45, lsim), which do not change; the start-up of a fresh
interpreter is bench_startup.py's (a child's CPU time is not this process's). The load
average at the start of each benchmark is stored with it (``extra_info``).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from bench_engine import DT, H, L, T, setup
from bench_large import inputs, mechanical

from railride.engine import discretize, simulate
from railride.engine.discretize import _cache as discretisations
from railride.engine.excitation import RailInputs, lead_motion
from railride.track import CosineBump

pytest.importorskip("pytest_benchmark")  # the bench extra


@pytest.fixture(autouse=True)
def load_average(benchmark):
    benchmark.extra_info["load_average_1min"] = os.getloadavg()[0]
    benchmark.extra_info["cores"] = os.cpu_count()


@pytest.fixture(scope="module")
def car():
    return setup()


def from_scratch(model, system, speeds, blocks=False):
    discretisations.clear()
    discrete = discretize(system, DT)
    motions = [lead_motion(v, T) for v in speeds]
    records = RailInputs(model, system, CosineBump(H, L), motions)
    u = records if blocks else records.block(0, records.shape[2])
    return simulate(discrete, u, n_samples=T.size)


def test_engine_single_case(benchmark, car):
    """bench_engine.py: the 10 s bump case at 60 m/s, discretisation included."""
    y = benchmark.pedantic(from_scratch, args=(*car, [60.0]), rounds=30, warmup_rounds=2)
    assert y.shape == (1, 1, T.size)


def test_engine_batch_of_64_speeds(benchmark, car):
    """bench_engine.py: 64 speeds at once, rail inputs per block."""
    speeds = np.linspace(15.0, 60.0, 64)
    y = benchmark.pedantic(
        from_scratch, args=(*car, speeds), kwargs={"blocks": True}, rounds=15, warmup_rounds=1
    )
    assert y.shape == (64, 1, T.size)


@pytest.mark.parametrize("first", [True, False], ids=["first-call", "repeated"])
def test_large_272_states(benchmark, first):
    """bench_large.py: 272 states, 10 s at 1 kHz; the first call includes the
    discretisation and the modal set-up."""
    system, u = mechanical(136), inputs()

    def run():
        if first:
            discretisations.clear()
        return simulate(discretize(system, DT), u)

    y = benchmark.pedantic(run, rounds=5, warmup_rounds=1)
    assert y.shape == (4, T.size)
