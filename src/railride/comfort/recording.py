"""Streaming a CSV recording through the comfort report (`evaluate_recording`).

The file (accelerations in m/s², optional time column in s) is read in chunks of bounded
size (`railride.comfort.recording_csv`) and fed through the quantities of
`railride.comfort.report.comfort_report`, so a recording of hours gives the same numbers as
the in-memory path, plus Sperling's Wz over consecutive records (`WzRecords`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import signal

from railride.comfort import en12299, sperling
from railride.comfort.en12299_index import duration_samples
from railride.comfort.recording_csv import GAP_POLICIES, CsvLayout, read_csv_chunks
from railride.comfort.report import ChannelStats, StreamingChannel, assemble
from railride.errors import InputError

__all__ = [
    "GAP_POLICIES",
    "PSD_SEGMENT_S",
    "SPERLING_DIRECTIONS",
    "WZ_FAMILIES",
    "WZ_RECORD_S",
    "RecordingResult",
    "WzRecords",
    "evaluate_recording",
    "read_csv_chunks",
]

PSD_SEGMENT_S = 10.0  # s, segment length of the spectra shown in plots
WZ_RECORD_S = 10.0  # s, default record length of Wz: the shipped seed-001 scenarios' record
SPERLING_DIRECTIONS = {"z": "vertical", "y": "lateral"}  # Sperling has no longitudinal form
WZ_FAMILIES = ("per_line_seed001", "per_line_original", "integral")


@dataclass
class RecordingResult:
    """Report of a recording plus the series the plots need.

    Attributes
    ----------
    report : dict
        The JSON-ready report (`railride.comfort.report.comfort_report`'s, plus "source",
        "gaps_filled" and each y and z channel's "sperling").
    cc : dict of str to (ndarray, ndarray)
        Channel → (window end times (s), Cc (m/s²)).
    psd : dict of str to (ndarray, ndarray)
        Channel → (frequencies (Hz), one-sided PSD ((m/s²)²/Hz)), Hann segments of
        `PSD_SEGMENT_S`; channels shorter than one segment are absent.
    """

    report: dict[str, Any]
    cc: dict[str, tuple[np.ndarray, np.ndarray]]
    psd: dict[str, tuple[np.ndarray, np.ndarray]]


class WzRecords:
    """Wz of one channel over consecutive records of ``record_s`` s, chunk by chunk.

    Memory: one record. Each record's mean (gravity, sensor offset) is removed first; a
    recording shorter than one record is evaluated whole; the samples after the last whole
    record are counted, not evaluated.

    Parameters
    ----------
    direction : {"vertical", "lateral"}
        Sperling's direction of the channel.
    fs : float
        Sampling rate (Hz).
    record_s : float
        Record length (s): it sets the line spacing of the per-line forms.

    Raises
    ------
    InputError
        A record shorter than one sample, or a rate that is not a positive number.

    References
    ----------
    "Modeling and control for Rail Vehicle with Comfort Evaluation" (seed 001), eqs. (16)–(18);
    E. Sperling and C. Betzhold, Glasers Annalen 80 (1956) 314–320, as cited (the original
    per-line form).

    Examples
    --------
    >>> import numpy as np
    >>> from railride.constants import G
    >>> t = np.arange(2500) / 200.0  # 12.5 s: one 10 s record and 2.5 s left over
    >>> records = WzRecords("vertical", 200.0, 10.0)
    >>> records.process(G + 0.1 * np.sin(2 * np.pi * 2.0 * t))  # gravity: the mean, removed
    >>> summary = records.summary()
    >>> summary["records"], summary["unused_s"], summary["line_spacing_hz"]
    (1, 2.5, 0.1)
    """

    def __init__(self, direction: str, fs: float, record_s: float):
        self.direction, self.fs = direction, fs
        self.n = duration_samples(record_s, fs, "--wz-record")
        self.held = np.zeros(0)
        self.records: list[dict[str, Any]] = []

    def process(self, x: np.ndarray) -> None:
        """Evaluate every record that the next chunk completes.

        Parameters
        ----------
        x : ndarray, shape (n,)
            The next samples of the channel (m/s²).
        """
        buf = np.concatenate((self.held, x))
        whole = buf.size // self.n
        for k in range(whole):
            self._evaluate(buf[k * self.n : (k + 1) * self.n])
        self.held = buf[whole * self.n :]

    def _evaluate(self, a: np.ndarray) -> None:
        self.records.append(sperling.wz_families(a - a.mean(), self.fs, self.direction))

    def summary(self) -> dict[str, Any]:
        """Max and mean of each family over the records, each record's values, the bands,
        the record length and line spacing, and the seconds not evaluated.

        Returns
        -------
        dict
            "direction"; "record_s", "unused_s" (s); "records" (count);
            "line_spacing_hz" (Hz); "mean_removed"; "bands_hz" (Hz, per form); per family
            of WZ_FAMILIES {"max", "mean", "values"} (Wz); "rating" (Sperling's words for
            the per-line max).
        """
        unused = self.held.size
        if not self.records and unused:
            self._evaluate(self.held)
            n, unused = self.held.size, 0
        else:
            n = self.n
        out: dict[str, Any] = {
            "direction": self.direction,
            "record_s": n / self.fs,
            "records": len(self.records),
            "unused_s": unused / self.fs,
            "line_spacing_hz": self.fs / n,
            "mean_removed": True,
            "bands_hz": {
                "per_line_seed001": list(sperling.LINES_BAND),
                "per_line_original": list(sperling.INTEGRAL_BAND),
                "integral": list(sperling.INTEGRAL_BAND),
            },
        }
        for family in WZ_FAMILIES:
            values = [r[family] for r in self.records]
            out[family] = {"max": max(values), "mean": float(np.mean(values)), "values": values}
        out["rating"] = sperling.rating(out["per_line_seed001"]["max"])
        return out


def evaluate_recording(
    path: str,
    rate: float | None = None,
    columns: str | None = None,
    *,
    time_column: str | None = None,
    gaps: str = "error",
    max_gap: float = 1.0,
    wb_variant: str = "iso8041",
    zone_blocks: int | None = en12299.ZONE_BLOCKS,
    chunk_rows: int = 100_000,
    progress: Callable[[int], object] | None = None,
    wz_record_s: float = WZ_RECORD_S,
) -> RecordingResult:
    """Stream a CSV recording through the comfort report.

    The same report as `railride.comfort.report.comfort_report` on the whole record, plus
    ``report["source"]``, ``report["gaps_filled"]`` and, for y and z channels, Sperling's
    Wz in its three families over records of ``wz_record_s`` s (`WzRecords`); memory is
    bounded by ``chunk_rows``.

    Parameters
    ----------
    path : str
        The CSV file: accelerations in m/s², an optional time column in s.
    rate : float, optional
        Sampling rate (Hz); optional with a time column.
    columns : str, optional
        The channels as "name=axis,…" or "name,…" (axes x, y, z in order); by default
        the columns named like axes, or up to three data columns.
    time_column : str, optional
        The time column's name, when it is not one of `recording_csv.TIME_NAMES`.
    gaps : {"error", "interpolate"}, default "error"
        Empty or NaN cells: an error, or filled linearly.
    max_gap : float, default 1.0
        Longest gap filled (s).
    wb_variant : {"iso8041", "en12299-coded"}, default "iso8041"
        The Wb parameter set.
    zone_blocks : int or None, default 60
        5 s blocks per N_MV zone.
    chunk_rows : int, default 100000
        Lines read at a time.
    progress : callable, optional
        Called with the bytes read after each chunk.
    wz_record_s : float, default 10.0
        Record length of Wz (s).

    Returns
    -------
    RecordingResult
        The report, and each channel's Cc and PSD for plots.

    Raises
    ------
    InputError
        Naming the file, line and column: a missing or unreadable file, bad cells, a time
        column that does not increase or disagrees with the rate, gaps under "error", a rate
        below the weightings' minimum, a recording shorter than 5 s, a bad Wz record length.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements. EN 12299:2009, Railway applications
    — Ride comfort for passengers — Measurement and evaluation. ISO 8041-1:2017, Human
    response to vibration — Measuring instrumentation — Part 1: General purpose vibration
    meters. E. Sperling and C. Betzhold, Glasers Annalen 80 (1956) 314–320, as cited.

    Examples
    --------
    A minute of a 5 Hz vertical sine, written with its time column:

    >>> import os, tempfile
    >>> import numpy as np
    >>> t = np.arange(12000) / 200.0  # 60 s at 200 Hz
    >>> path = os.path.join(tempfile.mkdtemp(), "ride.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("t,az\\n" + "".join(f"{ti:.3f},{0.3 * np.sin(10 * np.pi * ti):.6f}\\n" for ti in t))
    >>> result = evaluate_recording(path)
    >>> channel = result.report["channels"]["az"]
    >>> round(channel["a_w"], 3), channel["sperling"]["records"], sorted(result.psd)
    (0.218, 6, ['az'])
    """
    if not (math.isfinite(wz_record_s) and wz_record_s > 0):
        raise InputError(
            f"Wz record length must be a positive number of s, got {wz_record_s}", key="--wz-record"
        )
    streams: dict[str, StreamingChannel] = {}
    wz: dict[str, WzRecords] = {}
    psd: dict[str, _Spectrum] = {}
    fs, rows = 0.0, 0
    filled: dict[str, int] = {}
    try:
        for layout, fs, chunk, filled in read_csv_chunks(  # noqa: B007 (the last count is reported)
            path,
            rate,
            columns,
            time_column,
            gaps,
            max_gap,
            chunk_rows,
            progress,
        ):
            rows += len(next(iter(chunk.values())))
            _stream(streams, psd, wz, layout, fs, chunk, wb_variant, wz_record_s)
    except InputError as exc:  # the weightings' check of the rate: name the recording
        if exc.source is not None or exc.key != "fs":
            raise
        key = "--rate" if rate is not None else "time column"
        raise InputError(exc.message, source=path, key=key) from None
    if not streams:
        raise InputError("no data rows", source=path)
    if rows / fs < en12299.BLOCK_S:
        raise InputError(
            f"{rows} samples at {fs:g} Hz last {rows / fs:.3g} s, shorter than one "
            f"{en12299.BLOCK_S:g} s rms block of EN 12299 (Cc): nothing to rate",
            source=path,
        )
    report = assemble({n: s.st for n, s in streams.items()}, float(fs), wb_variant, zone_blocks)
    report["source"] = path
    for name, records in wz.items():
        report["channels"][name]["sperling"] = records.summary()
    if wz:
        report["unverified"] = sorted(
            set(report["unverified"]) | {"Sperling rating scale (comfort.md §1.7)"}
        )
    report["gaps_filled"] = dict(filled)
    spectra = {name: sp.density(fs) for name, sp in psd.items() if sp.count}
    cc = {n: (np.array(s.st.cc_t), np.array(s.st.cc)) for n, s in streams.items()}
    return RecordingResult(report, cc, spectra)


@dataclass
class _Spectrum:
    """Sum of the squared Hann-windowed spectra of one channel's whole segments so far."""

    nseg: int
    total: np.ndarray
    count: int = 0
    held: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def add(self, x: np.ndarray) -> None:
        buf = np.concatenate((self.held, x))
        whole = buf.size // self.nseg
        if whole:
            segs = signal.detrend(
                buf[: whole * self.nseg].reshape(whole, self.nseg), type="constant"
            )
            self.total += np.sum(np.abs(np.fft.rfft(segs * np.hanning(self.nseg))) ** 2, axis=0)
            self.count += whole
        self.held = buf[whole * self.nseg :]

    def density(self, fs: float) -> tuple[np.ndarray, np.ndarray]:
        """Frequencies (Hz) and the one-sided PSD ((m/s²)²/Hz), the mean over the segments."""
        scale = 2.0 / (fs * np.sum(np.hanning(self.nseg) ** 2) * self.count)
        return np.fft.rfftfreq(self.nseg, 1.0 / fs), self.total * scale


def _stream(
    streams: dict[str, StreamingChannel],
    psd: dict[str, _Spectrum],
    wz: dict[str, WzRecords],
    layout: CsvLayout,
    fs: float,
    chunk: dict[str, np.ndarray],
    wb_variant: str,
    wz_record_s: float,
) -> None:
    """Feed one chunk into the channels' streaming statistics, Wz records and spectra."""
    if not streams:
        nseg = 2 ** int(math.log2(max(PSD_SEGMENT_S * fs, 16)))
        for name, axis in layout.axes.items():
            st = ChannelStats(axis, en12299.FLOOR_WEIGHTING[axis])
            streams[name] = StreamingChannel(st, fs, wb_variant)
            if axis in SPERLING_DIRECTIONS:
                wz[name] = WzRecords(SPERLING_DIRECTIONS[axis], fs, wz_record_s)
            psd[name] = _Spectrum(nseg, np.zeros(nseg // 2 + 1))
    for name, x in chunk.items():
        streams[name].process(x)
        if name in wz:
            wz[name].process(x)
        psd[name].add(x)
