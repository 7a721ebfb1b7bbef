"""Independent simulations side by side, each in a forked child process.

A simulated run is two threads (the host and the drive peer) on one interpreter lock, so it
keeps one core busy; the worlds of a rehearsal are independent of each other, so on this
2-core machine two of them run in the time of one. Fork, not spawn: the work is a closure
over the prepared plan, the robot model and the scene (collision objects that do not pickle),
which a forked child already has; only its result, a JSON-like row, comes back through a pipe.
Each run connects to pybullet inside the child, so no physics client crosses the fork.
"""

from __future__ import annotations

import functools
import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from typing import TypeVar

R = TypeVar("R")
T = TypeVar("T")


def default_workers() -> int:
    """Runs at once: one per core, at most two (a rehearsal's batches are the nominal world and a corner)."""
    return max(1, min(2, os.cpu_count() or 1))


def can_fork() -> bool:
    return "fork" in mp.get_all_start_methods()


def run_side_by_side(calls: Sequence[Callable[[], R]]) -> list[R]:
    """Every call in a child process of its own, all at once; their results in order.

    An exception in a call is raised here (the first, in order) after every child has ended.
    Without fork (or with one call) the calls run here, one after the other.
    """
    if len(calls) <= 1 or not can_fork():
        return [call() for call in calls]
    ctx = mp.get_context("fork")
    children = []
    for call in calls:
        receive, send = ctx.Pipe(duplex=False)
        child = ctx.Process(target=_run_child, args=(call, send), daemon=True)
        child.start()
        send.close()
        children.append((child, receive))
    outcomes = []
    for child, receive in children:
        try:
            outcomes.append(receive.recv())
        except EOFError:
            outcomes.append(("error", RuntimeError(f"a simulation process died (exit code {child.exitcode})")))
        finally:
            receive.close()
            child.join()
    for status, value in outcomes:
        if status == "error":
            raise value
    return [value for _, value in outcomes]


def map_in_batches(fn: Callable[[T], R], items: Sequence[T], workers: int,
                   stop: Callable[[R], bool] | None = None) -> list[R]:
    """``fn`` of each item, ``workers`` items side by side at a time, results in order; with
    ``stop``, nothing after the first result it is true of (the rest of that batch is dropped)."""
    size = max(1, workers)
    out: list[R] = []
    for start in range(0, len(items), size):
        for result in run_side_by_side([functools.partial(fn, item) for item in items[start:start + size]]):
            out.append(result)
            if stop is not None and stop(result):
                return out
    return out


def _run_child(call: Callable[[], object], send: Connection) -> None:
    try:
        outcome = ("ok", call())
    except BaseException as exc:  # noqa: BLE001 - handed to the parent, which raises it
        outcome = ("error", exc)
    try:
        send.send(outcome)
    except Exception as exc:  # an unpicklable result or exception
        send.send(("error", RuntimeError(f"{type(outcome[1]).__name__}: {outcome[1]} ({exc})")))
    finally:
        send.close()
