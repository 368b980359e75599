"""One browser connection and what is waiting for it.

Two kinds of frame go to a browser. *Streams* (``sample``, ``status``) are snapshots:
while the previous write is still being flushed, a newer one replaces the one waiting
(the replaced one counted as skipped), so a slow browser gets the newest data and never a
backlog. *Events* (state changes, P_CT results, alarms, acknowledgements, scenario
changes, replies) must all arrive: they wait in a per-client queue, in order, and go out
before the streams as soon as the socket takes data again. A browser that lets more than
`EVENT_QUEUE` events pile up is disconnected, with the reason in the WebSocket close
frame (code `TOO_SLOW`); on reconnecting it gets the whole picture again in ``hello``.
"""

from __future__ import annotations

import collections

import tornado.websocket

EVENT_QUEUE = 2000  # events waiting for one browser before it is disconnected
TOO_SLOW = 4008  # WebSocket close code: the browser did not keep up with the events


class Client:
    """One browser: kind "gui" or "view"; `stream` and `event` queue frames (JSON text).

    Parameters
    ----------
    handler : tornado.websocket.WebSocketHandler
        The browser's connection.
    kind : str
        ``"gui"`` or ``"view"``.
    log : callable, optional
        Takes one line (str) for the gateway's log.
    """

    def __init__(self, handler, kind: str, log=lambda text: None):
        self.handler, self.kind, self.log = handler, kind, log
        self.pending = None  # the future of the last write, until flushed
        self.events: collections.deque[str] = collections.deque()
        self.streams: dict[str, str] = {}  # newest frame per stream kind
        self.skipped = 0
        self.events_sent = 0
        self.dropped_reason: str | None = None  # why the gateway disconnected it
        self.fps: float | None = None
        self.scale: float | None = None  # a 3D view's render resolution per CSS pixel
        self.delay_ms: float | None = None

    def stream(self, kind: str, text: str) -> None:
        """The newest frame of stream ``kind``; replaces one still waiting.

        Parameters
        ----------
        kind : str
            The stream (``sample``, ``status``).
        text : str
            The frame, JSON text.
        """
        if kind in self.streams:
            self.skipped += 1
        self.streams[kind] = text
        self._pump()

    def event(self, text: str) -> None:
        """A frame that must arrive; a browser too far behind is disconnected.

        Parameters
        ----------
        text : str
            The frame, JSON text.
        """
        if self.dropped_reason is not None:
            return
        if len(self.events) >= EVENT_QUEUE:
            self.dropped_reason = (
                f"disconnected by the gateway: {len(self.events)} events "
                f"waiting (limit {EVENT_QUEUE}); the browser did not keep up"
            )
            self.log(f"gui: {self.dropped_reason}")
            self.events.clear()
            self.streams.clear()
            self.handler.close(TOO_SLOW, self.dropped_reason[:120])
            return
        self.events.append(text)
        self._pump()

    @property
    def waiting(self) -> int:
        return len(self.events)

    def _pump(self, _future=None) -> None:
        """Write what waits (events first, in order) once the previous write is flushed."""
        if _future is not None and _future.exception() is not None:
            return  # the connection is gone
        if self.pending is not None and not self.pending.done():
            return
        texts = [*self.events, *self.streams.values()]
        if not texts:
            return
        self.events_sent += len(self.events)
        self.events.clear()
        self.streams.clear()
        try:
            for text in texts:
                future = self.handler.write_message(text)
        except tornado.websocket.WebSocketClosedError:
            self.pending = None
            return
        self.pending = future
        future.add_done_callback(self._pump)
