"""A UDP impairment relay: netem in user space, for links between the simulator's hosts.

Each route listens on one address and forwards every datagram to one target, from the
same socket (the target sees the relay as the sender). Per datagram, from a seeded
random generator, in this order: dropped (``loss``); else delayed by ``delay`` ± a uniform
``jitter`` (never below zero); held back ``hold`` more (``reorder``: later datagrams
overtake it); sent twice (``duplicate``: the copy right after the original). ``cut``
drops everything that arrives while it is set (a link pulled out).

What it did is counted twice: as actions (dropped, delayed, held, duplicated, cut) and as
a receiver following the protocol's sequence rules will count it, per flow (message type
and sender session, read from the header; anything else is one flow per route): by the
order of arrival at the relay, a datagram sent after one that arrived later is out of
order, a second copy of the newest is a duplicate, and every arrival between the first
and the newest sent that was not sent in order is lost (docs/protocol.md, Receiver rules).
Used where the kernel has no netem (`tc qdisc ... netem`), as on the project's machine.
"""

from __future__ import annotations

import heapq
import random
import select
import socket
from collections.abc import Iterable
from dataclasses import dataclass, field

from railride.realtime.clock import now_ns
from railride.realtime.protocol import MAGIC, MAX_DATAGRAM

FLOW_HEADER = 16  # bytes read for the flow key: magic, version, type, seq, session
FlowKey = tuple[int, ...]  # (message type, session) of a protocol datagram, () for others


@dataclass(frozen=True)
class Impairment:
    """What the relay does to each datagram: times in s, probabilities 0…1.

    Attributes
    ----------
    delay : float, default 0.0
        Delay of each datagram (s).
    jitter : float, default 0.0
        Half-width of the uniform spread about ``delay`` (s); the delay never goes below 0.
    loss : float, default 0.0
        Probability that a datagram is dropped.
    duplicate : float, default 0.0
        Probability that it is sent twice.
    reorder : float, default 0.0
        Probability that it is held back ``hold`` more, so later ones overtake it.
    hold : float, default 0.01
        How long a reordered datagram is held back (s).

    Raises
    ------
    ValueError
        A probability outside 0…1 or a time below 0.
    """

    delay: float = 0.0
    jitter: float = 0.0
    loss: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0
    hold: float = 0.01

    def __post_init__(self) -> None:
        for name in ("loss", "duplicate", "reorder"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in 0…1, got {getattr(self, name)}")
        for name in ("delay", "jitter", "hold"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be ≥ 0 s, got {getattr(self, name)}")


def fate(imp: Impairment, rng: random.Random) -> tuple[float, bool, int] | None:
    """What becomes of one datagram.

    Parameters
    ----------
    imp : Impairment
        The impairment.
    rng : random.Random
        The relay's seeded generator (one draw per decision, so a seed repeats a run).

    Returns
    -------
    tuple of (float, bool, int) or None
        None: dropped; else its delay (s), whether it is held back (``reorder``), and
        its copies (1, or 2 when duplicated).

    Examples
    --------
    >>> fate(Impairment(loss=1.0), random.Random(0)) is None
    True
    >>> fate(Impairment(delay=0.01), random.Random(0))
    (0.01, False, 1)
    """
    if rng.random() < imp.loss:
        return None
    d = max(imp.delay + rng.uniform(-imp.jitter, imp.jitter), 0.0)
    held = rng.random() < imp.reorder
    copies = 2 if rng.random() < imp.duplicate else 1
    return (d + imp.hold if held else d), held, copies


@dataclass
class FlowView:
    """One flow as its receiver counts it, from the arrival indices of what was sent.

    Attributes
    ----------
    first : int or None
        Arrival index of the first datagram sent on; None before.
    newest : int
        Arrival index of the newest sent on (-1 before).
    in_order, duplicate, out_of_order : int
        Datagrams the receiver takes in order, as duplicates, out of order.
    """

    first: int | None = None
    newest: int = -1
    in_order: int = 0
    duplicate: int = 0
    out_of_order: int = 0

    def sent(self, index: int) -> None:
        """Count a datagram as sent on to the receiver.

        Parameters
        ----------
        index : int
            Its arrival index in the flow (0, 1, … in the order it reached the relay).
        """
        if self.first is None:
            self.first = self.newest = index
            self.in_order = 1
        elif index > self.newest:
            self.newest, self.in_order = index, self.in_order + 1
        elif index == self.newest:
            self.duplicate += 1
        else:
            self.out_of_order += 1

    @property
    def lost(self) -> int:
        """What the receiver will count as lost: gaps in the sequence it took."""
        return 0 if self.first is None else self.newest - self.first + 1 - self.in_order


@dataclass
class RouteCounters:
    """What the relay did on one route: datagrams received, sent, dropped, delayed, held,
    duplicated, cut, send errors, and per flow what the receiver will count.

    Attributes
    ----------
    received, sent, dropped : int
        Datagrams that arrived, were sent on, were dropped (``loss``).
    delayed : int
        Sent later than they arrived (delay, jitter or hold > 0).
    held : int
        Held back by ``reorder``.
    duplicated : int
        Sent twice.
    cut : int
        Dropped while the link was cut.
    send_errors : int
        Sends the socket refused.
    flows : dict of FlowKey to FlowView
        Per flow, what its receiver will count.
    arrivals : dict of FlowKey to int
        Datagrams arrived per flow.
    """

    received: int = 0
    sent: int = 0
    dropped: int = 0
    delayed: int = 0
    held: int = 0
    duplicated: int = 0
    cut: int = 0
    send_errors: int = 0
    flows: dict[FlowKey, FlowView] = field(default_factory=dict)
    arrivals: dict[FlowKey, int] = field(default_factory=dict)

    def summary(self) -> dict[str, int | dict[str, int]]:
        """The counts, and what the receivers will count over all flows.

        Returns
        -------
        dict
            The counts by attribute name, and "as_received": {"lost", "out_of_order",
            "duplicate"} summed over the flows.
        """
        views = self.flows.values()
        return {
            "received": self.received,
            "sent": self.sent,
            "dropped": self.dropped,
            "delayed": self.delayed,
            "held": self.held,
            "duplicated": self.duplicated,
            "cut": self.cut,
            "send_errors": self.send_errors,
            "as_received": {
                "lost": sum(v.lost for v in views),
                "out_of_order": sum(v.out_of_order for v in views),
                "duplicate": sum(v.duplicate for v in views),
            },
        }


def flow_key(data: bytes) -> FlowKey:
    """The flow a datagram belongs to.

    Parameters
    ----------
    data : bytes
        One datagram.

    Returns
    -------
    tuple of int
        (message type, session) of a protocol datagram, () for anything else.
    """
    if len(data) >= FLOW_HEADER and data[:4] == MAGIC:
        return (int.from_bytes(data[6:8], "little"), int.from_bytes(data[12:16], "little"))
    return ()


class Relay:
    """Routes (listen, target) of (host, port) under one `Impairment` and seed; `step`
    moves what has arrived and what is due; ``cut`` drops all arrivals while True.

    Parameters
    ----------
    routes : iterable of ((str, int), (str, int))
        (listen, target) address pairs; each listen address is bound (port 0: any free).
    impairment : Impairment
        What is done to every datagram, on every route.
    seed : int, default 0
        Seed of the random generator (the same seed repeats a run's decisions).
    """

    def __init__(
        self,
        routes: Iterable[tuple[tuple[str, int], tuple[str, int]]],
        impairment: Impairment,
        seed: int = 0,
    ):
        self.impairment, self.rng, self.cut = impairment, random.Random(seed), False
        self.socks: list[socket.socket] = []
        self.addresses: list[tuple[str, int]] = []
        self.targets: list[tuple[str, int]] = []
        self.counters: list[RouteCounters] = []
        for listen, target in routes:
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            sock.bind(listen)
            sock.setblocking(False)
            self.socks.append(sock)
            self.addresses.append(sock.getsockname())
            self.targets.append(target)
            self.counters.append(RouteCounters())
        self.queue: list[
            tuple[int, int, int, FlowKey, int, bytes]
        ] = []  # (due ns, order, route, flow, index, data)
        self._order = 0

    def _arrive(self, route: int, data: bytes, t: int) -> None:
        c = self.counters[route]
        c.received += 1
        key = flow_key(data)
        index = c.arrivals.get(key, 0)
        c.arrivals[key] = index + 1
        if self.cut:
            c.cut += 1
            return
        outcome = fate(self.impairment, self.rng)
        if outcome is None:
            c.dropped += 1
            return
        delay, held, copies = outcome
        c.delayed += delay > 0
        c.held += held
        c.duplicated += copies - 1
        due = t + int(delay * 1e9)
        for _ in range(copies):
            heapq.heappush(self.queue, (due, self._order, route, key, index, data))
            self._order += 1

    def _send(self, route: int, key: FlowKey, index: int, data: bytes) -> None:
        c = self.counters[route]
        try:
            self.socks[route].sendto(data, self.targets[route])
        except OSError:
            c.send_errors += 1
            return
        c.sent += 1
        c.flows.setdefault(key, FlowView()).sent(index)

    def step(self, timeout: float) -> None:
        """Wait for arrivals or the next due datagram; take the arrivals, send what is due.

        Parameters
        ----------
        timeout : float
            Seconds to wait at most.
        """
        if self.queue:
            timeout = min(timeout, max((self.queue[0][0] - now_ns()) / 1e9, 0.0))
        readable, _, _ = select.select(self.socks, [], [], timeout)
        t = now_ns()
        for sock in readable:
            route = self.socks.index(sock)
            while True:
                try:
                    data = sock.recv(MAX_DATAGRAM + 64)
                except (BlockingIOError, InterruptedError):
                    break
                except OSError:  # an ICMP error from an earlier send
                    continue
                self._arrive(route, data, t)
        self.flush(now_ns())

    def flush(self, until_ns: int | None = None) -> None:
        """Send what is due, in due order.

        Parameters
        ----------
        until_ns : int, optional
            Send what is due by this time (ns, monotonic); None: all that is queued.
        """
        while self.queue and (until_ns is None or self.queue[0][0] <= until_ns):
            _, _, route, key, index, data = heapq.heappop(self.queue)
            self._send(route, key, index, data)

    def summary(self) -> dict[str, list[dict[str, object]]]:
        """Per route: its addresses and counts.

        Returns
        -------
        dict
            "routes": per route {"listen", "target"} ("host:port") and
            `RouteCounters.summary`.
        """
        return {
            "routes": [
                {
                    "listen": f"{a[0]}:{a[1]}",
                    "target": f"{t[0]}:{t[1]}",
                    **c.summary(),
                }
                for a, t, c in zip(self.addresses, self.targets, self.counters, strict=True)
            ]
        }

    def close(self) -> None:
        """Close the sockets."""
        for sock in self.socks:
            sock.close()
