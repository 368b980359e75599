"""Ride indices from spectra for a vehicle over a set of speeds: the spectral route.

One eigendecomposition and one rail response per vehicle (`railride.analysis.frf`); per
speed only the wheelbase phasors, the track spectra and the integrals change, so a sweep
of many speeds costs little more than one.
"""

from __future__ import annotations

import numpy as np

from railride.analysis.frf import WheelsetResponse, rail_response
from railride.analysis.ride import ride_indices
from railride.analysis.spectral import auto_psd, output_psd, rms
from railride.engine import state_space
from railride.errors import InputError
from railride.model.assembly import LinearModel
from railride.model.outputs import Output
from railride.track.spectra import spectrum

FREQUENCY_STEP = 0.02  # Hz: resolves the 5 s block statistics (≤ 0.1 Hz) and the modes' peaks
TOP_HZ = 80.0  # Hz: grid ceiling when no spectrum bounds it (ISO 8041 central region ends at 63 Hz)


def vehicle_outputs(model: LinearModel) -> dict[str, Output]:
    """The channels of `railride run` for a vertical car (scenario/run DEFAULT_OUTPUTS) or
    of a curving run for a lateral one.

    Parameters
    ----------
    model : LinearModel
        The vehicle.

    Returns
    -------
    dict of str to Output
        By channel name "<name>_<quantity>".

    Examples
    --------
    >>> from railride.vehicles import load
    >>> from railride.model.assembly import assemble
    >>> list(vehicle_outputs(assemble(load("seed-001").description)))[:2]
    ['car_body_centre_displacement', 'car_body_centre_acceleration']
    """
    if model.description.frame:
        from railride.scenario.curving import outputs_for

        outputs = outputs_for(model)
    else:
        from railride.scenario.run import DEFAULT_OUTPUTS

        outputs = [
            Output(name, q, body, model.description.body(above).cg, "z")
            for name, body, above, quantities in DEFAULT_OUTPUTS
            for q in quantities
        ]
    return {f"{o.name}_{o.quantity}": o for o in outputs}


def resolve_outputs(model: LinearModel, names, key: str = "output") -> list[Output]:
    """The named channels of `vehicle_outputs`.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    names : iterable of str
        Channel names.
    key : str, default "output"
        The option or key named in errors.

    Returns
    -------
    list of Output
        In the order of ``names``.

    Raises
    ------
    InputError
        An unknown name, naming ``key`` and listing the vehicle's channels.
    """
    known = vehicle_outputs(model)
    for name in names:
        if name not in known:
            raise InputError(
                f"unknown output {name!r}; this vehicle has: {', '.join(known)}", key=key
            )
    return [known[n] for n in names]


def components_for(model: LinearModel) -> tuple[str, ...]:
    """Track components that drive the model.

    Parameters
    ----------
    model : LinearModel
        The vehicle.

    Returns
    -------
    tuple of str
        ("vertical", "cross_level") for a vertical car; with "alignment" for a lateral one
        (a model in a moving frame).
    """
    return (
        ("vertical", "cross_level", "alignment")
        if model.description.frame
        else ("vertical", "cross_level")
    )


def grid(speeds, family: str | None, level=None, top: float | None = None, band=None) -> np.ndarray:
    """Uniform grid from 0 to the highest frequency the spectrum reaches at the fastest
    speed, step `FREQUENCY_STEP`.

    Parameters
    ----------
    speeds : sequence of float
        Speeds (m/s).
    family : str or None
        Spectrum family; None: up to `TOP_HZ`.
    level : int or str, optional
        FRA class or German level.
    top : float, optional
        Highest frequency (Hz), instead of V_max/λ_min.
    band : tuple of 2 floats, optional
        (λ_min, λ_max) in m; the spectrum's if omitted.

    Returns
    -------
    ndarray, shape (n_f,)
        Frequencies (Hz) from 0.

    Examples
    --------
    FRA class 5 (λ_min = 1.524 m) at up to 40 m/s: to 26.24 Hz in 0.02 Hz steps.

    >>> f = grid([20.0, 40.0], "fra", 5)
    >>> f.size, round(float(f[-1]), 2)
    (1313, 26.24)
    """
    if top is None:
        shortest = band[0] if band else spectrum(family, level).band[0] if family else None
        top = TOP_HZ if shortest is None else max(speeds) / shortest
    return np.arange(0.0, top + FREQUENCY_STEP / 2, FREQUENCY_STEP)


def direction_of(output: Output) -> str | None:
    """The direction of a channel that ride indices apply to.

    Parameters
    ----------
    output : Output
        A channel.

    Returns
    -------
    {"y", "z"} or None
        Its direction for an acceleration or specific force along y or z, else None.
    """
    if output.quantity in ("acceleration", "specific_force") and output.direction in ("y", "z"):
        return output.direction
    return None


class SpectralRoute:
    """A vehicle's outputs prepared for the spectral route on a frequency grid.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    outputs : list of Output
        The channels.
    f : array_like, shape (n_f,)
        Frequencies (Hz), uniform from 0 for the N_MV estimate (`grid`).
    """

    def __init__(self, model: LinearModel, outputs: list[Output], f):
        self.model, self.outputs, self.f = model, list(outputs), np.asarray(f, dtype=float)
        self.system = state_space(model, self.outputs, forces=False)
        self.track = WheelsetResponse(rail_response(self.system, self.f), model, self.f)

    def response(self, component: str, speed: float) -> np.ndarray:
        """H of every output per m of a track component at a speed.

        Parameters
        ----------
        component : {"vertical", "cross_level", "alignment"}
            The track component.
        speed : float
            Speed (m/s).

        Returns
        -------
        ndarray of complex, shape (n_outputs, n_f)
            Output unit per m of the component.
        """
        return self.track.response(component, speed)

    @property
    def components(self) -> tuple[str, ...]:
        return components_for(self.model)

    def psd(self, family: str, level, speed: float, band=None) -> np.ndarray:
        """Auto-PSDs of the outputs on a track spectrum at a speed.

        Parameters
        ----------
        family : str
            Spectrum family ("fra", "german").
        level : int or str
            FRA class or German level.
        speed : float
            Speed (m/s).
        band : tuple of 2 floats, optional
            (λ_min, λ_max) in m; the spectrum's if omitted.

        Returns
        -------
        ndarray, shape (n_outputs, n_f)
            One-sided PSDs ((output unit)²/Hz).
        """
        spectra = {c: spectrum(family, level, c) for c in self.components}
        responses = {c: self.response(c, speed) for c in spectra}
        return auto_psd(output_psd(responses, spectra, speed, self.f, band))

    def indices(self, family: str, level, speed: float, band=None) -> dict:
        """Per channel: rms, and for floor accelerations the ride indices (`ride_indices`).

        Parameters
        ----------
        family : str
            Spectrum family ("fra", "german").
        level : int or str
            FRA class or German level.
        speed : float
            Speed (m/s).
        band : tuple of 2 floats, optional
            (λ_min, λ_max) in m; the spectrum's if omitted.

        Returns
        -------
        dict of str to dict
            Per channel "<name>_<quantity>": "units", "rms" and the ride indices.
        """
        S = self.psd(family, level, speed, band)
        result = {}
        for out, G in zip(self.outputs, S, strict=True):
            direction = direction_of(out)
            entry = {"units": out.unit, "rms": float(rms(self.f, G))}
            if direction:
                entry.update(ride_indices(self.f, G, direction))
            result[f"{out.name}_{out.quantity}"] = entry
        return result


def sweep(
    model: LinearModel, outputs: list[Output], family: str, level, speeds, band=None
) -> list[dict]:
    """Ride indices per speed by the frequency-domain route.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    outputs : list of Output
        The channels.
    family : str
        Spectrum family ("fra", "german").
    level : int or str
        FRA class or German level.
    speeds : sequence of float
        Speeds (m/s).
    band : tuple of 2 floats, optional
        (λ_min, λ_max) in m; the spectrum's if omitted.

    Returns
    -------
    list of dict
        Per speed "speed_m_s", "speed_km_h" and "channels": per channel its "units" and
        "rms", and for floor accelerations the `ride_indices`.
    """
    route = SpectralRoute(model, outputs, grid(speeds, family, level, band=band))
    return [
        {
            "speed_m_s": float(v),
            "speed_km_h": float(v * 3.6),
            "channels": route.indices(family, level, v, band),
        }
        for v in speeds
    ]
