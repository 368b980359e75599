"""railride.heap: glibc's malloc thresholds raised once, by the engine's first run."""

import platform

import numpy as np
import pytest

import railride.engine.simulation as simulation
from railride import heap
from railride.engine import discretize, state_space
from railride.model.assembly import assemble
from railride.model.outputs import Output
from railride.vehicles import load


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="mallopt is glibc's")
def test_glibc_accepts_the_thresholds():
    assert heap.keep_freed_memory() is True
    assert heap.keep_freed_memory(heap.KEEP_BYTES // 2) is True


def test_the_engine_raises_them_once(monkeypatch):
    calls = []
    monkeypatch.setattr(simulation, "keep_freed_memory", lambda: calls.append(1) or True)
    monkeypatch.setattr(simulation, "_heap_kept", False)
    model = assemble(load("seed-001").description)
    discrete = discretize(state_space(model, [Output("a", "acceleration", "car_body")]), 1e-3)
    u = np.zeros((1, len(discrete.system.inputs), 10))
    simulation.simulate(discrete, u)
    simulation.simulate(discrete, u)
    assert calls == [1]
