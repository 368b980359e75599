"""The run state machine of the dynamics server, which owns it (docs/protocol.md):

    READY ──start──► RUNNING ──pause──► PAUSED ──resume──► RUNNING
                      │  └──(stands at the end of the line)──► ARRIVED
                      └──stop──► STOPPED (braking to a halt) ──start──► RUNNING
    reset (from PAUSED, STOPPED, ARRIVED, READY) ──► READY: at the start, at rest

`transition` is the whole table, a pure function shared by the dynamics server (which
applies it) and the GUI gateway (which refuses a command before sending it, with the
same reason). A command that does not apply in a state is refused with the reason.
"""

from __future__ import annotations

from railride.realtime.protocol import Action, RunState

RUN_STATES = (RunState.READY, RunState.RUNNING, RunState.PAUSED, RunState.STOPPED, RunState.ARRIVED)
ARRIVAL_DISTANCE = 5.0  # m: a train standing this close to the end of the run has arrived
STANDING_SPEED = 0.01  # m/s: below it the train stands

_REASONS = {
    (RunState.READY, Action.PAUSE): "the run has not started",
    (RunState.READY, Action.RESUME): "the run has not started",
    (RunState.READY, Action.STOP): "the train stands at the start already",
    (RunState.RUNNING, Action.START): "the train is running already",
    (RunState.RUNNING, Action.RESUME): "the run is not paused",
    (RunState.RUNNING, Action.RESET): "the train is running: stop or pause it first",
    (RunState.PAUSED, Action.START): "the run is paused: resume it",
    (RunState.PAUSED, Action.PAUSE): "the run is paused already",
    (RunState.STOPPED, Action.PAUSE): "the train is stopped",
    (RunState.STOPPED, Action.RESUME): "the run is not paused: start it",
    (RunState.STOPPED, Action.STOP): "the train is stopped already",
    (RunState.ARRIVED, Action.START): "the train is at the end of the line: reset to run again",
    (RunState.ARRIVED, Action.RESUME): "the train is at the end of the line: reset to run again",
    (RunState.ARRIVED, Action.PAUSE): "the train is at the end of the line",
    (RunState.ARRIVED, Action.STOP): "the train is at the end of the line",
}
_TARGETS = {
    Action.START: RunState.RUNNING,
    Action.RESUME: RunState.RUNNING,
    Action.PAUSE: RunState.PAUSED,
    Action.STOP: RunState.STOPPED,
    Action.RESET: RunState.READY,
}


class Refused(ValueError):
    """A run command that does not apply in the current state (the message says why)."""


def transition(state: RunState, action: Action) -> RunState:
    """The run state after a run command.

    Parameters
    ----------
    state : RunState
        The run state now.
    action : Action
        The operator's command; Action.NONE (settings only) leaves the state.

    Returns
    -------
    RunState
        The state the command leads to.

    Raises
    ------
    Refused
        The command does not apply in ``state``; the message says why.

    Examples
    --------
    >>> transition(RunState.READY, Action.START).name
    'RUNNING'
    >>> transition(RunState.RUNNING, Action.RESET)
    Traceback (most recent call last):
    ...
    railride.realtime.run_control.Refused: reset refused: the train is running: stop or pause it first
    """
    if action == Action.NONE:
        return state
    reason = _REASONS.get((state, action))
    if reason is None and state not in RUN_STATES:
        reason = f"the dynamics server is {state.name}"
    if reason is not None:
        raise Refused(f"{action.name.lower()} refused: {reason}")
    return _TARGETS[action]


def arrived(state: RunState, s: float, v: float, s_end: float) -> bool:
    """Whether a running train has arrived at the end of its run.

    Parameters
    ----------
    state : RunState
        The run state.
    s, v : float
        Position (m) and speed (m/s) of the train.
    s_end : float
        The end of the run (m).

    Returns
    -------
    bool
        True when it is RUNNING, stands (below `STANDING_SPEED`) and is within
        `ARRIVAL_DISTANCE` of ``s_end``.

    Examples
    --------
    >>> arrived(RunState.RUNNING, 996.0, 0.0, 1000.0), arrived(RunState.RUNNING, 990.0, 0.0, 1000.0)
    (True, False)
    """
    return state == RunState.RUNNING and v < STANDING_SPEED and s_end - s <= ARRIVAL_DISTANCE
