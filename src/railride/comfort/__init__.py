"""Ride comfort: pure functions, arrays and a sampling rate in, numbers or arrays out.

Modules: `sperling` (Wz, both families; its spectral lines in `spectrum`), `weighting`
(ISO 8041-1 weightings), `iso2631` (ISO 2631-1 quantities, with `iso2631_total`), `en12299`
(Cc, N_MV, `floor_comfort`; N_VA, N_VD, P_CT, P_DE from `en12299_complete` and
`en12299_transitions`), `report` (one JSON-ready report of several channels), `recording`
(CSV recordings in chunks, read by `recording_csv`).
"""

from railride.comfort import en12299, iso2631, weighting
from railride.comfort.en12299 import (
    continuous_comfort,
    floor_comfort,
    mean_comfort,
    n_mv,
    p_ct,
    p_de,
)
from railride.comfort.iso2631 import crest_factor, msdv, mtvv, running_rms, vdv, weighted_rms
from railride.comfort.report import comfort_report
from railride.comfort.sperling import (
    SperlingResult,
    amplitude_spectrum,
    correction_f,
    rating,
    weighting_b,
    wz_families,
    wz_integral,
    wz_lines_original,
    wz_lines_weighted,
)
from railride.comfort.weighting import apply_weighting, digital_sos, weighting_factor

__all__ = [
    "SperlingResult",
    "amplitude_spectrum",
    "apply_weighting",
    "comfort_report",
    "continuous_comfort",
    "correction_f",
    "crest_factor",
    "digital_sos",
    "en12299",
    "floor_comfort",
    "iso2631",
    "mean_comfort",
    "msdv",
    "mtvv",
    "n_mv",
    "p_ct",
    "p_de",
    "rating",
    "running_rms",
    "vdv",
    "weighted_rms",
    "weighting",
    "weighting_b",
    "weighting_factor",
    "wz_families",
    "wz_integral",
    "wz_lines_original",
    "wz_lines_weighted",
]
