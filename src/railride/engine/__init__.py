"""One engine: exact fixed-step discretisation, a stepping interface, batched runs."""

from railride.engine.discretize import DiscreteModel, discretize
from railride.engine.simulation import Simulation, simulate
from railride.engine.statespace import StateSpace, state_space

__all__ = ["DiscreteModel", "Simulation", "StateSpace", "discretize", "simulate", "state_space"]
