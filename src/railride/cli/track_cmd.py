"""`railride track LINE` — summary of a line's curves, plots, and synthesised irregularities."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import typer
from rich.table import Table

from railride.cli import Output, app
from railride.errors import InputError
from railride.files import check_output, staged_folder, to_json
from railride.track import quasistatic as qs
from railride.track.irregularities import synthesise
from railride.track.linefile import resolve_line
from railride.track.spectra import COMPONENTS, parse_spectrum


def _curve_rows(line, v, limit):
    rows = []
    for n, c in enumerate(line.curves(), start=1):
        k, D = 1.0 / c.radius, c.cant  # magnitudes: the curve's own direction
        row = {
            "curve": n,
            "direction": c.direction,
            "btc_km": float(line.km(c.btc)),
            "bcc_km": float(line.km(c.bcc)),
            "ecc_km": float(line.km(c.ecc)),
            "etc_km": float(line.km(c.etc)),
            "radius_m": c.radius,
            "cant_mm": D * 1e3,
            "entry_m": c.bcc - c.btc,
            "arc_m": c.ecc - c.bcc,
            "exit_m": c.etc - c.ecc,
            "equilibrium_speed_kmh": float(qs.kmh(qs.equilibrium_speed(k, D, line.rail_spacing))),
            "max_speed_kmh": float(qs.kmh(qs.max_speed(k, D, limit, line.rail_spacing))),
        }
        if v is not None:
            row["cant_deficiency_mm"] = float(qs.cant_deficiency(v, k, D, line.rail_spacing)) * 1e3
            row["lateral_acceleration_ms2"] = float(
                qs.lateral_acceleration(v, k, D, line.rail_spacing)
            )
        rows.append(row)
    return rows


def _irregularity_summary(irr):
    return {
        "spectra": {c: s.label for c, s in irr.spectra.items()},
        "band_m": list(irr.band),
        "seed": irr.seed,
        "period_m": irr.period,
        "rms_mm": {c: float(np.std(irr.samples(c)[1])) * 1e3 for c in irr.spectra},
        "target_rms_mm": {
            c: float(np.sqrt(s.variance(*irr.band))) * 1e3 for c, s in irr.spectra.items()
        },
        "verified": {c: s.verified for c, s in irr.spectra.items()},
    }


def _plots(line, irr, directory: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = np.linspace(0.0, line.length, max(2001, int(line.length)))
    x, y = line.position(s)
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(x, y)
    ax.set(xlabel="x (m)", ylabel="y (m, left)", title=f"Plan view: {line.name}")
    ax.set_aspect("equal", adjustable="datalim")
    fig.savefig(directory / "plan.png", dpi=120)
    plt.close(fig)
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    km = line.km(s)
    a1.plot(km, line.curvature(s) * 1e3)
    a1.set(ylabel="curvature (1/km, > 0 left)")
    a2.plot(km, line.cant(s) * 1e3)
    a2.set(xlabel="kilometre post (km)", ylabel="cant (mm, right rail up)")
    fig.suptitle(f"Curvature and cant: {line.name}")
    fig.savefig(directory / "curvature_cant.png", dpi=120)
    plt.close(fig)
    written = ["plan.png", "curvature_cant.png"]
    if irr is not None:
        from scipy.signal import welch

        fig, axes = plt.subplots(2, 2, figsize=(10, 8))
        # strict=False: four panels, one per synthesised component (fewer leave panels empty)
        for ax, (name, spec) in zip(axes.ravel(), irr.spectra.items(), strict=False):
            _, z = irr.samples(name)
            f, p = welch(z, fs=1.0 / irr.dx, nperseg=min(len(z), 1 << 14))
            omega, est = 2 * np.pi * f[1:], p[1:] / (2 * np.pi)
            band = (omega >= 2 * np.pi / irr.band[1]) & (omega <= 2 * np.pi / irr.band[0])
            ax.loglog(omega[band], est[band], label="synthesised (Welch)")
            ax.loglog(omega[band], spec.psd(omega[band]), "k--", label="target")
            ax.set(
                title=spec.label + ("" if spec.verified else " (unverified)"),
                xlabel="Ω (rad/m)",
                ylabel="S (m²/(rad/m), one-sided)",
            )
            ax.legend(fontsize=8)
        fig.tight_layout()
        name = (
            "psd_" + "_".join(next(iter(irr.spectra.values())).label.split()[:-1]).lower() + ".png"
        )
        fig.savefig(directory / name, dpi=120)
        plt.close(fig)
        written.append(name)
    return written


@app.command()
def track(
    line: str = typer.Argument(
        ..., help="A shipped line (e.g. jungang) or a file (TOML or railML)."
    ),
    speed: float = typer.Option(
        None, help="Speed (km/h) for cant deficiency; default: the line speed."
    ),
    cant_deficiency_limit: float = typer.Option(
        150.0, help="Cant-deficiency limit (mm) for the maximum speed."
    ),
    plot: Path = typer.Option(
        None,
        help="Folder for PNG plots: replaced if railride wrote it, "
        "refused if it holds other files (unless --force).",
    ),
    force: bool = typer.Option(
        False, "--force", help="Replace the --plot folder even if railride did not write it."
    ),
    irregularity: str = typer.Option(
        None, help="Synthesise irregularities: 'fra:1'…'fra:6', 'german:low|high'."
    ),
    seed: int = typer.Option(0, help="Random seed of the irregularities."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON."),
) -> None:
    """Curves, lengths, cant, equilibrium speed, cant deficiency and maximum speed of a line.
    \f

    Parameters
    ----------
    line : str
        LINE: a shipped line (e.g. ``jungang``) or a file (TOML or railML).
    speed : float or None
        ``--speed``: speed (km/h) for the cant deficiency; default the line speed.
    cant_deficiency_limit : float
        ``--cant-deficiency-limit``: cant-deficiency limit (mm) that sets the maximum speed.
    plot : Path or None
        ``--plot``: folder for the PNG plots, replaced if railride wrote it.
    force : bool
        ``--force``: replace the ``--plot`` folder even if railride did not write it.
    irregularity : str or None
        ``--irregularity``: synthesise irregularities, ``fra:1`` … ``fra:6``,
        ``german:low`` or ``german:high``.
    seed : int
        ``--seed``: random seed of the irregularities.
    as_json : bool
        ``--json``: print JSON instead of the table.

    Raises
    ------
    InputError
        An unknown or invalid line, a bad speed or irregularity, or a ``--plot`` folder
        railride did not write (without ``--force``).
    """
    ln = resolve_line(line)
    if plot is not None:
        check_output(
            plot,
            inputs=[ln.source] if ln.source and Path(ln.source).is_file() else [],
            force=force,
            key="--plot",
        )
    if speed is not None and not (math.isfinite(speed) and speed > 0):
        raise InputError(f"must be > 0 km/h, got {speed}", key="--speed")
    if not (math.isfinite(cant_deficiency_limit) and cant_deficiency_limit >= 0):
        raise InputError(
            f"must be >= 0 mm, got {cant_deficiency_limit}", key="--cant-deficiency-limit"
        )
    v = speed / 3.6 if speed is not None else float(ln.speed(0.0)) if ln.speeds else None
    rows = _curve_rows(ln, v, cant_deficiency_limit / 1e3)
    irr = None
    if irregularity:
        family, level = parse_spectrum(irregularity, key="--irregularity")
        band = {"fra": 304.8, "german": 150.0}[family]
        irr = synthesise(family, level, max(ln.length, band), seed=seed, components=COMPONENTS)
    out = {
        "line": ln.name,
        "source": ln.source,
        "length_m": ln.length,
        "start_km": ln.start_km,
        "end_km": float(ln.km(ln.length)),
        "rail_spacing_mm": ln.rail_spacing * 1e3,
        "speed_kmh": None if v is None else v * 3.6,
        "cant_deficiency_limit_mm": cant_deficiency_limit,
        "curves": rows,
    }
    if irr is not None:
        out["irregularity"] = _irregularity_summary(irr)
    if plot is not None:
        with staged_folder(plot, "railride track --plot") as staging:
            out["plots"] = [str(plot / p) for p in _plots(ln, irr, staging)]
    if as_json:
        typer.echo(to_json(out, indent=2))
        return
    console = Output()
    console.print(
        f"[bold]{ln.name}[/bold]  km {ln.start_km:.3f}–{ln.km(ln.length):.3f}, length {ln.length:.1f} m, "
        f"{len(rows)} curves, G = {ln.rail_spacing * 1e3:.0f} mm"
        + (f", V = {v * 3.6:.0f} km/h" if v is not None else "")
    )
    table = Table()
    cols = [
        "#",
        "dir",
        "BTC km",
        "BCC km",
        "ECC km",
        "ETC km",
        "R m",
        "cant mm",
        "trans. m",
        "arc m",
        "V_eq km/h",
        f"V_max km/h (I≤{cant_deficiency_limit:g})",
    ] + (["I mm", "a_q m/s²"] if v is not None else [])
    for c in cols:
        table.add_column(c, justify="right")
    for r in rows:
        cells = [
            str(r["curve"]),
            r["direction"],
            f"{r['btc_km']:.3f}",
            f"{r['bcc_km']:.3f}",
            f"{r['ecc_km']:.3f}",
            f"{r['etc_km']:.3f}",
            f"{r['radius_m']:.0f}",
            f"{r['cant_mm']:.0f}",
            f"{r['entry_m']:.0f}/{r['exit_m']:.0f}",
            f"{r['arc_m']:.0f}",
            f"{r['equilibrium_speed_kmh']:.0f}",
            f"{r['max_speed_kmh']:.0f}",
        ]
        if v is not None:
            cells += [f"{r['cant_deficiency_mm']:.0f}", f"{r['lateral_acceleration_ms2']:.2f}"]
        table.add_row(*cells)
    console.print(table)
    if irr is not None:
        summary = out["irregularity"]
        console.print(f"Irregularities, band {irr.band[0]:g}–{irr.band[1]:g} m, seed {seed}:")
        for c in irr.spectra:
            flag = "" if summary["verified"][c] else "  (unverified spectrum)"
            console.print(
                f"  {summary['spectra'][c]}: rms {summary['rms_mm'][c]:.2f} mm "
                f"(target {summary['target_rms_mm'][c]:.2f} mm){flag}"
            )
    for p in out.get("plots", []):
        console.print(f"wrote {p}")
