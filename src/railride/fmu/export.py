"""Export a vehicle's linear model as an FMI 2.0 co-simulation FMU (pythonfmu).

The FMU carries the engine's discrete model (`railride.engine.discretize`, exact, Hermite
hold of the rail inputs) as plain numbers in ``resources/model.json`` and the numpy
recurrence of `railride.fmu.slave`; every engine input is an FMU input (rail and frame
inputs with their rates, actuator forces) and the chosen channels are its outputs, each
with its SI unit.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from railride.engine import discretize, state_space
from railride.engine.discretize import DiscreteModel
from railride.errors import InputError
from railride.model.assembly import ROTATIONS, LinearModel
from railride.model.description import MountedPoint
from railride.model.outputs import Output

SLAVE_MODULE = "railride_vehicle"  # the script's name inside the FMU
DEFAULT_QUANTITIES = ("acceleration", "specific_force")  # the ride channels

# FMI 2.0 unit definitions: exponents of the SI base units
UNITS: dict[str, dict[str, int]] = {
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
}
OUTPUT_UNITS = {
    "displacement": "m",
    "velocity": "m/s",
    "acceleration": "m/s2",
    "specific_force": "m/s2",
    "deflection": "m",
    "rotation": "rad",
    "angular_velocity": "rad/s",
}
INPUT_KINDS = {  # engine input kind → (unit of a translation, of a rotation, description)
    "w": ("m", "rad", "prescribed input displacement (rail under a wheel, or a bolster angle)"),
    "wdot": ("m/s", "rad/s", "its rate (drives the contact damping; Hermite hold)"),
    "v": ("m/s", "rad/s", "moving frame's velocity at the body coordinate"),
    "vdot": ("m/s2", "rad/s2", "moving frame's acceleration at the body coordinate"),
    "f": ("N", "N", "actuator force, +f on its upper end (zero-order hold)"),
}


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    Attributes
    ----------
    name : str
        Its FMI name (`fmi_name`).
    unit : str
        Its SI unit, a key of `UNITS`.
    description : str
        What it is.
    """

    name: str
    unit: str
    description: str


def fmi_name(engine_name: str) -> str:
    """FMI structured name of an engine input or output.

    Parameters
    ----------
    engine_name : str
        As `StateSpace.inputs` names it.

    Returns
    -------
    str
        The colons turned into dots.

    Examples
    --------
    >>> fmi_name("w:z:w1.left")
    'w.z.w1.left'
    """
    return engine_name.replace(":", ".")


def default_outputs(known: dict[str, Output]) -> list[str]:
    """The ride channels of a vehicle (accelerations and specific forces), by name.

    Parameters
    ----------
    known : dict of str to Output
        The vehicle's channels by name (`railride.analysis.sweep.vehicle_outputs`).

    Returns
    -------
    list of str
        Those of quantity "acceleration" or "specific_force", in order.
    """
    return [name for name, out in known.items() if out.quantity in DEFAULT_QUANTITIES]


def input_variables(model: LinearModel, inputs: Sequence[str]) -> list[Variable]:
    """Unit and description of every engine input.

    Parameters
    ----------
    model : LinearModel
        The vehicle (its bolster inputs are rotations).
    inputs : sequence of str
        Engine input names as `StateSpace.inputs` ("w:rail_1_left", "f:actuator_1_left", …).

    Returns
    -------
    list of Variable
        One per input: m, m/s, m/s2 or N for translations and forces, rad, rad/s, rad/s2
        for rotations.
    """
    angles = {e.a.channel for e in model.description.elements if isinstance(e.a, MountedPoint)}
    result = []
    for name in inputs:
        kind, channel = name.split(":", 1)
        translation, rotation, text = INPUT_KINDS[kind]
        rotating = channel in angles or channel.split(".")[-1] in ROTATIONS
        result.append(
            Variable(fmi_name(name), rotation if rotating else translation, f"{channel}: {text}")
        )
    return result


def output_variables(model: LinearModel, outputs: Sequence[Output]) -> list[Variable]:
    """Unit and description of each output channel ("<name>_<quantity>").

    Parameters
    ----------
    model : LinearModel
        The vehicle (its bolster inputs are rotations).
    outputs : sequence of Output
        The channels.

    Returns
    -------
    list of Variable
        One per channel, its unit from `OUTPUT_UNITS` (reactions: N, or N.m at a bolster).
    """
    angles = {e.a.channel for e in model.description.elements if isinstance(e.a, MountedPoint)}
    result = []
    for out in outputs:
        if out.quantity == "reaction":
            unit = "N.m" if out.channel in angles else "N"
            where = f"input {out.channel}"
        else:
            unit = OUTPUT_UNITS[out.quantity]
            where = out.element or f"{out.body} at {list(out.at)} m along {out.direction}"
        name = f"{out.name}_{out.quantity}"
        result.append(Variable(name, unit, f"{out.quantity.replace('_', ' ')} of {where}"))
    return result


def model_data(name: str, discrete: DiscreteModel, model: LinearModel) -> dict:
    """What the slave reads from model.json.

    Parameters
    ----------
    name : str
        The model's name.
    discrete : DiscreteModel
        The exact discrete model the FMU steps.
    model : LinearModel
        The vehicle (its bolster inputs are rotations).

    Returns
    -------
    dict
        JSON-ready: "model_name", "description", "dt" (s), "shapes", the matrices Phi,
        Gamma, C, D, S as row-major lists, "inputs" and "outputs" (`Variable` fields) and
        "units" (`UNITS`).
    """
    system = discrete.system
    matrices = {
        "Phi": discrete.Phi,
        "Gamma": discrete.Gamma,
        "C": discrete.C,
        "D": discrete.D,
        "S": discrete.S,
    }
    return {
        "model_name": name,
        "description": f"railride vehicle {name}: {len(system.states)} states, "
        f"exact discretisation at dt = {discrete.dt:g} s ({discrete.hold} hold)",
        "dt": discrete.dt,
        "shapes": {k: list(m.shape) for k, m in matrices.items()},
        **{k: m.ravel().tolist() for k, m in matrices.items()},
        "inputs": [v.__dict__ for v in input_variables(model, system.inputs)],
        "outputs": [v.__dict__ for v in output_variables(model, system.outputs)],
        "units": UNITS,
    }


def identifier(name: str) -> str:
    """A C identifier for the model (FMI modelIdentifier).

    Parameters
    ----------
    name : str
        The vehicle's name.

    Returns
    -------
    str
        Every character not a letter or digit turned into "_", prefixed "railride_" if it
        does not start with a letter.

    Examples
    --------
    >>> identifier("seed-001"), identifier("001")
    ('seed_001', 'railride_001')
    """
    text = "".join(c if c.isalnum() else "_" for c in name)
    return text if text[:1].isalpha() else f"railride_{text}"


def check_target(out: Path, force: bool) -> None:
    """Refuse, before any work, an --out that is not a new .fmu file in a writable folder.

    Parameters
    ----------
    out : Path
        The FMU file to write.
    force : bool
        Accept an existing file (replaced).

    Raises
    ------
    InputError
        A name not ending in .fmu, a folder, an existing file without ``force``, a missing
        or unwritable folder, naming --out.
    """
    if out.suffix != ".fmu":
        raise InputError("must be a file name ending in .fmu", source=str(out), key="--out")
    if out.is_dir():
        raise InputError(
            "is a folder; give a file name ending in .fmu", source=str(out), key="--out"
        )
    if out.exists() and not force:
        raise InputError("exists; give --force to replace it", source=str(out), key="--out")
    if not out.parent.is_dir():
        raise InputError(f"{out.parent} is not an existing folder", source=str(out), key="--out")
    shutil.rmtree(staging_beside(out))


def staging_beside(out: Path) -> Path:
    """A new empty folder beside ``out``: the FMU is built there, then moved into place.

    Parameters
    ----------
    out : Path
        The FMU file to write.

    Returns
    -------
    Path
        The hidden folder ".<name>.*" beside it.

    Raises
    ------
    InputError
        None can be made, naming --out.
    """
    try:
        return Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    except OSError as exc:
        raise InputError(
            f"cannot write in {out.parent}: {exc.strerror}", source=str(out), key="--out"
        ) from None


def check_time_step(dt: float) -> None:
    """Refuse a communication step that is not a finite number of seconds > 0.

    Parameters
    ----------
    dt : float
        The step (s).

    Raises
    ------
    InputError
        Naming --time-step.

    Examples
    --------
    >>> check_time_step(0.0)
    Traceback (most recent call last):
    railride.errors.InputError: --time-step: must be a finite number of seconds > 0, got 0.0
    """
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"must be a finite number of seconds > 0, got {dt}", key="--time-step")


def build(name: str, discrete: DiscreteModel, model: LinearModel, out: Path) -> Path:
    """Write the FMU to ``out``: built in a temporary folder beside it, then moved into
    place, so a failure leaves nothing behind.

    Parameters
    ----------
    name : str
        The model identifier (`identifier`).
    discrete : DiscreteModel
        The exact discrete model.
    model : LinearModel
        The vehicle (its bolster inputs are rotations).
    out : Path
        The FMU file (checked by `check_target`).

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    InputError
        pythonfmu missing (the [fmu] extra), or no folder can be made beside ``out``.
    """
    try:
        from pythonfmu import FmuBuilder
    except ImportError:
        raise InputError(
            "needs pythonfmu: pip install 'railride[fmu]'", key="railride fmu"
        ) from None
    staging = staging_beside(out)
    try:
        source = staging / "source"
        source.mkdir()
        script = source / f"{SLAVE_MODULE}.py"
        script.write_text(
            (resources.files("railride.fmu") / "slave.py").read_text(encoding="utf-8"),
            encoding="utf-8",
        )
        data = source / "model.json"
        data.write_text(json.dumps(model_data(name, discrete, model)), encoding="utf-8")
        built = staging / f"{name}.fmu"
        try:
            FmuBuilder.build_FMU(
                script,
                dest=built,
                project_files=[data],
                canHandleVariableCommunicationStepSize=False,
            )
        finally:  # the builder leaves the script's folder on the path
            while str(source) in sys.path:
                sys.path.remove(str(source))
            sys.modules.pop(SLAVE_MODULE, None)
        os.replace(built, out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return out


def export(
    vehicle: str,
    out: Path,
    outputs: Sequence[str] | None = None,
    dt: float = 1e-3,
    force: bool = False,
) -> tuple[Path, DiscreteModel]:
    """Export a vehicle as an FMI 2.0 co-simulation FMU.

    Parameters
    ----------
    vehicle : str
        A shipped vehicle's name or a vehicle file.
    out : Path
        The FMU file (.fmu).
    outputs : sequence of str, optional
        Channel names as `railride frf --output` takes them; the ride channels
        (`default_outputs`) if omitted.
    dt : float, default 1e-3
        The fixed communication step (s), the step of the exact discretisation.
    force : bool, default False
        Replace an existing ``out``.

    Returns
    -------
    path : Path
        ``out``.
    discrete : DiscreteModel
        The discrete model the FMU steps.

    Raises
    ------
    InputError
        Naming the option at fault: unknown vehicle or output, bad step, unwritable ``out``.
    """
    from railride.analysis.sweep import resolve_outputs, vehicle_outputs
    from railride.model.assembly import assemble
    from railride.vehicles import load

    out = Path(out)
    check_time_step(dt)
    check_target(out, force)
    loaded = load(vehicle)
    model = assemble(loaded.description)
    names = list(outputs) if outputs else default_outputs(vehicle_outputs(model))
    if not names:
        raise InputError("no output channel given", key="--outputs")
    channels = resolve_outputs(model, names, key="--outputs")
    discrete = discretize(state_space(model, channels), dt)
    return build(identifier(loaded.name), discrete, model, out), discrete
