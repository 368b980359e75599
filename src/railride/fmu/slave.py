"""The slave of an exported FMU: the engine's discrete recurrence, in numpy alone.

This file is copied into the FMU (``resources/``) beside ``model.json``, the matrices
`railride.fmu.export` wrote; the FMU imports neither railride nor scipy. Per
communication step of exactly dt (the step the model was discretised at):

    y[k] = C ξ[k] + D u[k]    (read after the inputs u[k] of t_k are set)
    ξ[k+1] = Φ ξ[k] + Γ u[k]  (doStep from t_k to t_k + dt)

which is `railride.engine.Simulation.step`. At the end of initialisation the state is
the vehicle at rest where the inputs are as set then, ξ = −S u (`Simulation.reset` with
``u0``). Units are SI, written in the model description as FMI unit definitions.
"""

from __future__ import annotations

import json
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

MODEL_FILE = "model.json"
STEP_TOLERANCE = 1e-9  # relative: a communication step this close to dt is dt


class RailrideVehicle(Fmi2Slave):
    """A railride vehicle's linear model as an FMI 2.0 co-simulation slave (module
    docstring); the FMU's importer constructs it.

    Parameters
    ----------
    **kwargs
        What pythonfmu's ``Fmi2Slave`` takes (instance name, resources folder, …); the
        model is read from ``model.json`` in the resources folder.
    """

    author = "railride"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        data = json.loads((Path(self.resources) / MODEL_FILE).read_text(encoding="utf-8"))
        self.modelName = data["model_name"]
        self.description = data["description"]
        self.dt = float(data["dt"])
        self.default_experiment = DefaultExperiment(start_time=0.0, step_size=self.dt)
        self.Phi, self.Gamma, self.C, self.D, self.S = (
            np.array(data[key], dtype=float).reshape(data["shapes"][key])
            for key in ("Phi", "Gamma", "C", "D", "S")
        )
        self.units = data["units"]
        self.u = np.zeros(self.Gamma.shape[1])
        self.xi = np.zeros(self.Phi.shape[0])
        for j, variable in enumerate(data["inputs"]):
            self.register_variable(
                Real(
                    variable["name"],
                    start=0.0,
                    causality=Fmi2Causality.input,
                    variability=Fmi2Variability.continuous,
                    description=variable["description"],
                    getter=lambda j=j: self.u[j],
                    setter=lambda value, j=j: self.u.__setitem__(j, value),
                )
            )
        self._unit_of = {v["name"]: v["unit"] for v in data["inputs"] + data["outputs"]}
        for i, variable in enumerate(data["outputs"]):
            self.register_variable(
                Real(
                    variable["name"],
                    causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous,
                    description=variable["description"],
                    getter=lambda i=i: self.C[i] @ self.xi + self.D[i] @ self.u,
                )
            )

    def exit_initialization_mode(self):
        """At rest where the inputs are as set: ξ = −S u."""
        self.xi = -self.S @ self.u

    def do_step(self, current_time: float, step_size: float) -> bool:
        """ξ ← Φ ξ + Γ u over one step of exactly dt.

        Parameters
        ----------
        current_time : float
            t_k (s).
        step_size : float
            The communication step (s); must be dt (to 1e-9 relative).

        Returns
        -------
        bool
            False (an error logged) for another step size.
        """
        if abs(step_size - self.dt) > STEP_TOLERANCE * self.dt:
            self.log(
                f"communication step {step_size!r} s: this FMU steps at dt = {self.dt!r} s only",
                Fmi2Status.error,
            )
            return False
        self.xi = self.Phi @ self.xi + self.Gamma @ self.u
        return True

    def to_xml(self, model_options=None) -> Element:
        """The model description with SI unit definitions and each variable's unit.

        Parameters
        ----------
        model_options : dict, optional
            pythonfmu's model options.

        Returns
        -------
        xml.etree.ElementTree.Element
            The modelDescription root.
        """
        root = super().to_xml(model_options or {})
        definitions = Element("UnitDefinitions")
        for name, exponents in self.units.items():
            unit = SubElement(definitions, "Unit", name=name)
            SubElement(unit, "BaseUnit", {k: str(v) for k, v in exponents.items()})
        after = [child.tag for child in root].index("CoSimulation") + 1
        root.insert(after, definitions)
        for variable in root.iter("ScalarVariable"):
            variable.find("Real").set("unit", self._unit_of[variable.get("name")])
        outputs = root.find("ModelStructure/Outputs")
        if outputs is not None:  # outputs are "calculated" at initialisation too
            initial = SubElement(root.find("ModelStructure"), "InitialUnknowns")
            for unknown in outputs:
                SubElement(initial, "Unknown", index=unknown.get("index"))
        return root
