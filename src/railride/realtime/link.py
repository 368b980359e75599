"""Non-blocking UDP endpoints speaking `railride.realtime.protocol`.

One socket per node, bound to its receiving port, used to send as well. A sender that
runs at a fixed rate can write payloads in place into a datagram allocated once per type
(`Endpoint.datagram`, `send_datagram`) instead of building message objects. Each `poll`
drains what the kernel holds, up to `POLL_LIMIT` datagrams, so a slow subscriber gets the
newest data (`latest`), never a backlog, and a flood does not keep it in its drain. The receive buffer is made large (``rcvbuf``, capped by the
kernel's rmem_max): a full UDP buffer drops the *newest* datagrams, so it must hold what
arrives while the subscriber is busy.

Receiver rules per (message type, sender session), with serial-number arithmetic mod 2³²
(`SequenceTracker`): a seq equal to the last one is a duplicate, a slightly older one is
out of order — both dropped and counted; a step forward counts the missing ones as lost;
a jump far either way is dropped and counted, and re-bases the session only when the next
packet follows on from it. A packet from a new session (a restarted peer) starts the
tracking afresh. Packets that do not decode (truncated,
wrong magic or version, unknown type, bad values) are dropped and counted by reason.
"""

from __future__ import annotations

import os
import select
import socket
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from railride.errors import InputError
from railride.realtime.clock import now_ns
from railride.realtime.protocol import (
    HEADER,
    MAGIC,
    MAX_DATAGRAM,
    SIZES,
    VERSION,
    Datagram,
    Header,
    Message,
    MsgType,
    ProtocolError,
    decode,
    encode,
)
from railride.realtime.signing import TAG_SIZE as TAG_SIZE  # re-exported: the link's names
from railride.realtime.signing import Signer as Signer
from railride.realtime.signing import read_key as read_key

WINDOW = 1 << 12  # seq ahead or behind the last accepted still taken as one stream (8 s at 500 Hz)
RCVBUF = 1 << 20  # bytes asked for the receive buffer
SESSIONS_KEPT = 8  # sessions tracked per message type (a few peers, restarts)
SENT = {t: f"sent_{t.name}" for t in MsgType}  # Counters.by_type keys
RECEIVED = {t: f"recv_{t.name}" for t in MsgType}
POLL_LIMIT = 512  # datagrams taken per poll at most: a flood cannot hold a node in its drain
Destinations = Iterable[tuple[str, int]]  # (host, port) of each receiver


def parse_address(text: str, default_host: str = "127.0.0.1") -> tuple[str, int]:
    """An address as (host, port).

    Parameters
    ----------
    text : str
        ``host:port``, or ``port`` alone.
    default_host : str, default "127.0.0.1"
        The host when ``text`` names none.

    Returns
    -------
    tuple of (str, int)
        Host and port.

    Raises
    ------
    InputError
        Not a number for the port, or a port outside 0–65535.

    Examples
    --------
    >>> parse_address("10.0.0.2:47100"), parse_address("47101")
    (('10.0.0.2', 47100), ('127.0.0.1', 47101))
    """
    host, _, port = text.rpartition(":")
    try:
        number = int(port)
    except ValueError:
        raise InputError(f"not an address HOST:PORT: {text!r}", key="address") from None
    if not 0 <= number <= 65535:
        raise InputError(f"port out of range: {number}", key="address")
    return (host or default_host, number)


def free_port_block(n: int, host: str = "127.0.0.1") -> int:
    """The first of consecutive UDP ports free just now (a second simulator's base port).

    Parameters
    ----------
    n : int
        How many consecutive ports.
    host : str, default "127.0.0.1"
        Where they must be free.

    Returns
    -------
    int
        The first port of the block.

    Raises
    ------
    OSError
        No such block found in 50 tries.
    """
    for _ in range(50):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.bind((host, 0))
            base = probe.getsockname()[1]
        if base + n > 65535:
            continue
        socks = []
        try:
            for port in range(base, base + n):
                socks.append(socket.socket(socket.AF_INET, socket.SOCK_DGRAM))
                socks[-1].bind((host, port))
            return base
        except OSError:
            continue
        finally:
            for sock in socks:
                sock.close()
    raise OSError(f"no {n} consecutive free UDP ports on {host}")


@dataclass
class Counters:
    """What an endpoint counted: packets accepted and dropped by reason, sent, lost.

    Attributes
    ----------
    received : int
        Packets accepted.
    malformed, version : int
        Datagrams that did not decode: malformed, or of another protocol version.
    duplicate, out_of_order : int
        Packets dropped as a duplicate or out of order (`SequenceTracker`).
    lost, resync : int
        Packets missing from the sequences; new sessions seen after the first.
    jumps, rebased : int
        Packets with a seq further than WINDOW from the last (dropped); sessions re-based
        after a jump (the next packet followed on from it).
    unauthenticated, refused : int
        With a key, datagrams without a valid tag; packets accepted here and refused by
        the node's own range checks.
    sent, send_errors : int
        Datagrams sent, and sends the socket refused.
    by_type : dict of str to int
        Packets sent and received per type ("sent_<TYPE>", "recv_<TYPE>").
    """

    received: int = 0
    malformed: int = 0
    version: int = 0
    duplicate: int = 0
    out_of_order: int = 0
    lost: int = 0
    resync: int = 0
    jumps: int = 0
    rebased: int = 0
    unauthenticated: int = 0
    refused: int = 0
    sent: int = 0
    send_errors: int = 0
    by_type: dict[str, int] = field(default_factory=dict)

    @property
    def dropped(self) -> int:
        """Packets rejected, over all reasons."""
        return (
            self.malformed
            + self.version
            + self.duplicate
            + self.out_of_order
            + self.jumps
            + self.unauthenticated
            + self.refused
        )


class SequenceTracker:
    """Accept or reject packets by (type, session, seq); counts into ``counters``.

    Within a session, serial-number arithmetic mod 2³²: a seq equal to the last accepted is
    a duplicate, one up to `WINDOW` behind it is out of order (both dropped); one up to
    `WINDOW` ahead is accepted and the gap counted as lost. Anything further away either
    way is a jump: dropped and counted, and remembered; the next packet that follows on
    from it within the window re-bases the session there (a peer that really jumped is
    followed after one packet). A single forged or stray seq therefore costs nothing and
    two forged in a row cost the genuine sender one packet, never the stream.

    Parameters
    ----------
    counters : Counters
        Where it counts.
    """

    def __init__(self, counters: Counters):
        self.counters = counters
        self._last: dict[int, dict[int, int]] = {}  # type → session → last seq
        self._jumped: dict[tuple[int, int], int] = {}  # (type, session) → seq of a jump

    def accept(self, header: Header) -> bool:
        """Whether a packet is taken (in order, not a duplicate, not a jump); counts what
        it is not, and what went missing.

        Parameters
        ----------
        header : Header
            The packet's header.

        Returns
        -------
        bool
        """
        sessions = self._last.setdefault(header.type, {})
        last = sessions.get(header.session)
        if last is None:
            if sessions:
                self.counters.resync += 1
            if len(sessions) >= SESSIONS_KEPT:
                gone = next(iter(sessions))
                sessions.pop(gone)
                self._jumped.pop((header.type, gone), None)
            sessions[header.session] = header.seq
            return True
        delta = (header.seq - last) & 0xFFFFFFFF
        if 0 < delta <= WINDOW:
            self.counters.lost += delta - 1
            sessions[header.session] = header.seq
            return True
        if delta == 0:
            self.counters.duplicate += 1
            return False
        if delta >= (1 << 32) - WINDOW:
            self.counters.out_of_order += 1
            return False
        return self._jump(sessions, header)

    def _jump(self, sessions: dict[int, int], header: Header) -> bool:
        """A seq far from the last: re-base if it follows on from the previous jump."""
        key = (header.type, header.session)
        previous = self._jumped.get(key)
        if previous is not None and 0 < (header.seq - previous) & 0xFFFFFFFF <= WINDOW:
            del self._jumped[key]
            sessions[header.session] = header.seq
            self.counters.rebased += 1
            return True
        self._jumped[key] = header.seq
        self.counters.jumps += 1
        return False


@dataclass
class Packet:
    """A datagram accepted.

    Attributes
    ----------
    header : Header
        Its header.
    message : Message or None
        Its message; None: a header the GUI gateway took without its payload.
    source : tuple of (str, int)
        Who sent it (host, port).
    t_recv_ns : int
        When it arrived (ns, monotonic clock).
    """

    header: Header
    message: Message | None
    source: tuple[str, int]
    t_recv_ns: int


class Endpoint:
    """A UDP socket bound to ``bind`` (host, port; port 0 for any), non-blocking. With a
    ``key`` (bytes, `read_key`) every datagram sent carries its `Signer` tag and every one
    received without a valid tag is dropped and counted (``unauthenticated``).

    Parameters
    ----------
    bind : tuple of (str, int), default ("127.0.0.1", 0)
        The address to bind (port 0: any free one).
    rcvbuf : int or None, default RCVBUF
        Receive buffer asked for (bytes; capped by the kernel); None: the kernel's.
    tap : callable or None
        Sees every datagram received: tap(bytes, source, t_recv_ns).
    key : bytes or None
        The shared key; None: unsigned.

    Raises
    ------
    InputError
        The address cannot be bound (key ``address``).
    """

    def __init__(
        self,
        bind: tuple[str, int] = ("127.0.0.1", 0),
        rcvbuf: int | None = RCVBUF,
        tap: Callable[[bytes, tuple[str, int], int], object] | None = None,
        key: bytes | None = None,
    ):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        if rcvbuf:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        try:
            self.sock.bind(bind)
        except OSError as exc:
            self.sock.close()
            raise InputError(
                f"cannot bind UDP {bind[0]}:{bind[1]}: {exc.strerror}", key="address"
            ) from None
        self.sock.setblocking(False)
        self.address = self.sock.getsockname()
        self.session = int.from_bytes(os.urandom(4), "little") or 1
        self.counters = Counters()
        self.tracker = SequenceTracker(self.counters)
        self.latest: dict[MsgType, Packet] = {}  # newest per type
        self.tap = tap  # callable(bytes, source, t_recv_ns): sees every datagram received
        self._seq: dict[int, int] = {}
        self._datagrams = {t: bytearray(size) for t, size in SIZES.items()}
        self.signer = Signer(key) if key else None

    def _next_seq(self, mtype: MsgType) -> int:
        """The seq for the next packet of ``mtype``, counted as sent."""
        seq = self._seq.get(mtype, 0)
        self._seq[mtype] = (seq + 1) & 0xFFFFFFFF
        by_type = self.counters.by_type
        by_type[SENT[mtype]] = by_type.get(SENT[mtype], 0) + 1
        return seq

    def send(self, message: Message, destinations: Destinations, sim_time: float) -> None:
        """Send a message to each receiver: its type's next seq, stamped now.

        Parameters
        ----------
        message : Message
            Any of the message classes.
        destinations : iterable of (str, int)
            (host, port) of each receiver.
        sim_time : float
            Simulation time (s) for the header.
        """
        mtype = message.TYPE
        data = encode(message, self._next_seq(mtype), self.session, now_ns(), sim_time)
        self.send_raw(data, destinations)

    def datagram(self, mtype: MsgType) -> bytearray:
        """The datagram of a type, allocated once for `send_datagram`.

        Parameters
        ----------
        mtype : MsgType
            The message type.

        Returns
        -------
        bytearray
            `SIZES` [mtype] bytes: write the payload in place, after the header
            (`HEADER_SIZE`), in layout order.
        """
        return self._datagrams[mtype]

    def send_datagram(self, mtype: MsgType, destinations: Destinations, sim_time: float) -> None:
        """As `send`, for the payload already written in `datagram` (mtype): stamped and
        sent, no message object, no new bytes.

        Parameters
        ----------
        mtype : MsgType
            The message type.
        destinations : iterable of (str, int)
            (host, port) of each receiver.
        sim_time : float
            Simulation time (s) for the header.
        """
        data = self._datagrams[mtype]
        HEADER.pack_into(
            data, 0, MAGIC, VERSION, mtype, self._next_seq(mtype), self.session, now_ns(), sim_time
        )
        self.send_raw(data, destinations)

    def send_raw(self, data: Datagram, destinations: Destinations) -> None:
        """Send bytes as they are (signed when the endpoint has a key) to each receiver;
        send errors are counted, not raised.

        Parameters
        ----------
        data : bytes, bytearray or memoryview
            One datagram.
        destinations : iterable of (str, int)
            (host, port) of each receiver.
        """
        if self.signer is not None:
            data = self.signer.sign(data)
        for dest in destinations:
            try:
                self.sock.sendto(data, dest)
                self.counters.sent += 1
            except OSError:
                self.counters.send_errors += 1

    def poll(self, limit: int = POLL_LIMIT) -> list[Packet]:
        """Drain the socket; updates ``latest``.

        Parameters
        ----------
        limit : int, default POLL_LIMIT
            Datagrams taken at most; the rest wait for the next poll (a peer sending
            faster than this node decodes does not stall its loop).

        Returns
        -------
        list of Packet
            The packets accepted, in arrival order; the rest are counted by reason.
        """
        accepted: list[Packet] = []
        for _ in range(limit):
            try:
                data, source = self.sock.recvfrom(MAX_DATAGRAM + 1)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # e.g. ICMP port unreachable reported on this socket
                continue
            t = now_ns()
            if self.tap is not None:
                self.tap(data, source, t)
            body: Datagram = data
            if self.signer is not None:
                verified = self.signer.verify(data)
                if verified is None:
                    self.counters.unauthenticated += 1
                    continue
                body = verified
            try:
                header, message = decode(body)
            except ProtocolError as exc:
                if str(exc).startswith("version"):
                    self.counters.version += 1
                else:
                    self.counters.malformed += 1
                continue
            if not self.tracker.accept(header):
                continue
            self.counters.received += 1
            key = RECEIVED[header.type]
            self.counters.by_type[key] = self.counters.by_type.get(key, 0) + 1
            packet = Packet(header, message, source, t)
            self.latest[header.type] = packet
            accepted.append(packet)
        return accepted

    def wait_readable(self, timeout: float) -> None:
        """Block until a datagram is waiting or ``timeout`` passes.

        Parameters
        ----------
        timeout : float
            Seconds at most (negative: none).
        """
        select.select([self.sock], [], [], max(timeout, 0.0))

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()

    def summary(self) -> dict[str, int]:
        """Every counter, and the packets sent and received per type.

        Returns
        -------
        dict of str to int
            The `Counters` by name and ``by_type``'s entries.
        """
        c = self.counters
        return {
            "sent": c.sent,
            "received": c.received,
            "malformed": c.malformed,
            "version": c.version,
            "unauthenticated": c.unauthenticated,
            "refused": c.refused,
            "duplicate": c.duplicate,
            "out_of_order": c.out_of_order,
            "jumps": c.jumps,
            "lost": c.lost,
            "resync": c.resync,
            "rebased": c.rebased,
            "send_errors": c.send_errors,
            **c.by_type,
        }
