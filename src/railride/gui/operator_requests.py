"""The operator's requests from a browser (JSON over the WebSocket), applied to the
gateway: ``run`` (start, stop, pause, reset), ``set`` (runtime settings), ``scenario``
(another line, vehicle, strategy or scenario file: a restart of the processes when this
gateway owns them), ``record`` and ``ack`` (a log entry); ``fps`` is a 3D view's report.
Each is checked by `railride.gui.commands`; a bad one is answered with an error naming
its field, and nothing is sent.
"""

from __future__ import annotations

import asyncio
import json
import time
from dataclasses import asdict, replace

from railride.gui.clients import Client
from railride.gui.commands import (
    SCENARIO_FIELDS,
    SET_FIELDS,
    CommandError,
    Settings,
    apply_scenario,
    apply_set,
    load_choice,
    only,
    run_command,
    set_command,
)
from railride.gui.context import build_context
from railride.gui.monitor import Monitor


async def handle(gateway, client: Client, message: dict) -> dict:
    """Handle one browser message to ``gateway`` (a `railride.gui.gateway.Gateway`); the
    reply (ack or error naming the field), or {} for none.

    Parameters
    ----------
    gateway : railride.gui.gateway.Gateway
        The gateway.
    client : Client
        The browser that sent it (an ``fps`` report updates it).
    message : dict
        The message: ``type`` ``fps``, ``run``, ``set``, ``record``, ``ack`` or
        ``scenario`` (`railride.gui.commands`), and an optional ``id``.

    Returns
    -------
    dict
        ``{"type": "ack", "id", "settings"}``, ``{"type": "error", "id", "field",
        "message"}``, or {} for an ``fps`` report.
    """
    kind = message.get("type")
    ident = message.get("id")
    try:
        if kind == "fps":
            client.fps, client.delay_ms = message.get("fps"), message.get("delay_ms")
            client.scale = message.get("scale")
            return {}
        if kind == "run":
            request = {k: v for k, v in message.items() if k not in ("type", "id")}
            gateway.send(
                run_command(
                    request,
                    gateway.monitor.run_state
                    if gateway.monitor.alive("dynamics", time.monotonic())
                    else None,
                )
            )
        elif kind == "set":
            only(message, SET_FIELDS)
            gateway.settings = apply_set(gateway.settings, message, gateway.context.speed_max)
            gateway.monitor.compensation = gateway.settings.compensation
            gateway.send(set_command(gateway.settings, message))
        elif kind == "record":
            only(message, ("on",))
            _record(gateway, message.get("on"))
        elif kind == "ack":
            try:
                gateway.post_log(gateway.log_book.acknowledge(message.get("entry")))
            except KeyError:
                raise CommandError("entry", f"no log entry {message.get('entry')!r}") from None
        elif kind == "scenario":
            await _scenario(gateway, {k: v for k, v in message.items() if k != "id"})
        else:
            raise CommandError("type", f"expected run, set, scenario, record or ack, got {kind!r}")
    except CommandError as exc:
        gateway.errors += 1
        gateway.log(f"gui: refused {message!r}: {exc}")
        return {"type": "error", "id": ident, "field": exc.field, "message": str(exc)}
    return {"type": "ack", "id": ident, "settings": asdict(gateway.settings)}


async def _scenario(gateway, message: dict) -> None:
    if gateway.busy:
        raise CommandError("scenario", "a restart is under way; try again when it is done")
    if "file" in message:  # one of the offered scenario files
        only(message, ("file",))
        if gateway.restart_processes is None:
            raise CommandError(
                "file",
                "loading a scenario restarts the processes; this "
                "gateway does not own them (use `railride simulator`)",
            )
        settings, scenario, base, _ = load_choice(
            message["file"], gateway.choices, gateway.settings.motion
        )
        await _restart(gateway, settings, (scenario, base), message["file"])
        return
    only(message, SCENARIO_FIELDS + SET_FIELDS)
    settings = apply_scenario(gateway.settings, message, gateway.folders)
    changed = [f for f in SCENARIO_FIELDS if getattr(settings, f) != getattr(gateway.settings, f)]
    if changed and gateway.restart_processes is None:
        raise CommandError(
            changed[0],
            "changing the line, vehicle, strategy or motion base "
            "restarts the processes; this gateway does not own them "
            "(use `railride simulator`)",
        )
    loop = asyncio.get_running_loop()
    generation = gateway.context.generation + 1
    context = (
        await loop.run_in_executor(None, build_context, settings, generation)
        if changed
        else gateway.context
    )
    runtime = {k: v for k, v in message.items() if k in SET_FIELDS}
    if not changed:
        gateway.settings = apply_set(settings, runtime, context.speed_max)
        gateway.monitor.compensation = gateway.settings.compensation
        gateway.send(set_command(gateway.settings, runtime))
        return
    settings = replace(apply_set(settings, runtime, context.speed_max), speed=None)
    await _restart(gateway, settings, None, gateway.chosen, context)


async def _restart(gateway, settings: Settings, scenario, chosen, context=None) -> None:
    """Restart the processes on ``settings`` (and a new ``scenario``: (its model, its
    folder)); then tell the browsers."""
    loop = asyncio.get_running_loop()
    if context is None:
        context = await loop.run_in_executor(
            None, build_context, settings, gateway.context.generation + 1
        )
    gateway.busy = True
    gateway.event({"type": "restarting"})
    try:
        await loop.run_in_executor(
            None, gateway.restart_processes, settings, *([] if scenario is None else [scenario])
        )
    finally:
        gateway.busy = False
    gateway.settings, gateway.context, gateway.chosen = settings, context, chosen
    gateway.monitor = Monitor(
        json.loads(context.line_json), context.floor_gain, settings.compensation
    )
    gateway.event({"type": "scenario", "config": gateway.config()})


def _record(gateway, on) -> None:
    """Start (``on``) or stop the recording of the datagrams."""
    if not isinstance(on, bool):
        raise CommandError("on", f"expected true or false, got {on!r}")
    if on == (gateway.outputs.recorder is not None):
        raise CommandError("on", f"the recording is {'on' if on else 'off'} already")
    if on:
        path = gateway.outputs.start_recording(gateway.settings.name)
        entry = gateway.log_book.note("gateway", f"recording to {path}")
    else:
        path, count = gateway.outputs.stop_recording()
        entry = gateway.log_book.note("gateway", f"recording stopped: {count} datagrams in {path}")
    gateway.post_log([entry])
    gateway.event({"type": "recording", **gateway.recording_view()})
