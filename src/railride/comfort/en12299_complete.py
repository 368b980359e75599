"""EN 12299 complete methods [R]: mean comfort seated (N_VA) and standing (N_VD).

From the 5 s rms sequences (m/s², `railride.comfort.en12299.block_rms`) of the floor, the
seat pan and the seat back, per evaluation zone; the coefficients are recalled, unverified
(comfort.md §4.5) and flagged in each result.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from railride.comfort.en12299_index import ZONE_BLOCKS, ComfortIndex, flags, percentile, zones


def n_va(
    z_floor: npt.ArrayLike,
    y_seat: npt.ArrayLike,
    z_seat: npt.ArrayLike,
    x_back: npt.ArrayLike,
    zone_blocks: int | None = ZONE_BLOCKS,
) -> ComfortIndex:
    """Complete method, seated: N_VA = 4·a_ZP95 + 2·√(a_YA95² + a_ZA95²) + 4·a_XD95 [R].

    Parameters
    ----------
    z_floor, y_seat, z_seat, x_back : array_like, shape (n_blocks,)
        5 s rms sequences (m/s²) of floor z (Wb), seat pan y (Wd) and z (Wb), seat back
        x (Wc).
    zone_blocks : int or None, default 60
        Blocks per evaluation zone; None: the whole record.

    Returns
    -------
    ComfortIndex
        N_VA per zone.

    Raises
    ------
    InputError
        Sequences of different lengths, or fewer blocks than one zone.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (mean comfort, complete method, seated N_VA; coefficients recalled [R]).

    Examples
    --------
    >>> import numpy as np
    >>> index = n_va(*(np.full(60, v) for v in (0.1, 0.3, 0.4, 0.05)))
    >>> round(index.values[0], 12)  # 4·0.1 + 2·0.5 + 4·0.05
    1.6
    """
    shaped, unused = zones({"ZP": z_floor, "YA": y_seat, "ZA": z_seat, "XD": x_back}, zone_blocks)
    p = {k: percentile(v, 95.0) for k, v in shaped.items()}
    values = 4.0 * p["ZP"] + 2.0 * np.sqrt(p["YA"] ** 2 + p["ZA"] ** 2) + 4.0 * p["XD"]
    return ComfortIndex(
        "N_VA",
        values.tolist(),
        {f"{k}95": v.tolist() for k, v in p.items()},
        zone_blocks,
        unused,
        flags("n_va", "percentile", "zone"),
    )


def n_vd(
    x_floor: npt.ArrayLike,
    y_floor: npt.ArrayLike,
    z_floor: npt.ArrayLike,
    zone_blocks: int | None = ZONE_BLOCKS,
) -> ComfortIndex:
    """Complete method, standing: N_VD = 3·√(16·a_XP50² + 4·a_YP50² + a_ZP50²) + 5·a_YP95 [R].

    Parameters
    ----------
    x_floor, y_floor, z_floor : array_like, shape (n_blocks,)
        5 s rms sequences (m/s²) of floor x, y (Wd) and z (Wb).
    zone_blocks : int or None, default 60
        Blocks per evaluation zone; None: the whole record.

    Returns
    -------
    ComfortIndex
        N_VD per zone.

    Raises
    ------
    InputError
        Sequences of different lengths, or fewer blocks than one zone.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (mean comfort, complete method, standing N_VD; coefficients recalled [R]).

    Examples
    --------
    >>> import numpy as np
    >>> index = n_vd(np.full(60, 0.0), np.full(60, 0.1), np.full(60, 0.0))
    >>> round(index.values[0], 12)  # 3·√(4·0.01) + 5·0.1
    1.1
    """
    shaped, unused = zones({"XP": x_floor, "YP": y_floor, "ZP": z_floor}, zone_blocks)
    p50 = {k: percentile(v, 50.0) for k, v in shaped.items()}
    y95 = percentile(shaped["YP"], 95.0)
    values = (
        3.0 * np.sqrt(16.0 * p50["XP"] ** 2 + 4.0 * p50["YP"] ** 2 + p50["ZP"] ** 2) + 5.0 * y95
    )
    pct = {f"{k}50": v.tolist() for k, v in p50.items()} | {"YP95": y95.tolist()}
    return ComfortIndex(
        "N_VD", values.tolist(), pct, zone_blocks, unused, flags("n_vd", "percentile", "zone")
    )
