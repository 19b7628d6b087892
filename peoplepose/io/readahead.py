"""Read ahead: load the items of a sequence in a background thread, a bounded number ahead.

Reading an MCAP chunk is a file read and a decompression, and both release the GIL; done in
a thread they overlap the per-frame work of the thread that uses the chunks, as a ROS bag
player's read-ahead queue does. Items come out in order, each with what loading it gave or
raised, and closing the iterator stops the thread.
"""

from __future__ import annotations

import os
import queue
import threading
from collections.abc import Callable, Generator, Iterable
from typing import Generic, NamedTuple, TypeVar

from peoplepose.errors import ParameterError

Item = TypeVar("Item")
Loaded = TypeVar("Loaded")
READ_AHEAD = 2
"""Items loaded ahead of the one in use: memory holds at most this many more than one."""
READ_AHEAD_VARIABLE = "PEOPLEPOSE_READ_AHEAD"
_POLL_S = 0.05


def read_ahead() -> int:
    """How many chunks a reader loads ahead: ``$PEOPLEPOSE_READ_AHEAD`` (0: no thread), else
    ``READ_AHEAD``."""
    text = os.environ.get(READ_AHEAD_VARIABLE, "").strip()
    if not text:
        return READ_AHEAD
    if not text.isdigit():
        msg = f"{READ_AHEAD_VARIABLE}={text!r}: must be a whole number of chunks, 0 for none"
        raise ParameterError(msg)
    return int(text)


class _Done(NamedTuple):
    """The end of the items, or the error that ended loading them."""

    error: BaseException | None


class _Result(NamedTuple, Generic[Item, Loaded]):
    item: Item
    loaded: Loaded


def prefetched(
    items: Iterable[Item], load: Callable[[Item], Loaded], ahead: int = READ_AHEAD
) -> Generator[tuple[Item, Loaded], None, None]:
    """``(item, load(item))`` for each of ``items`` in order, ``load`` running in a thread up
    to ``ahead`` items before the consumer (``ahead=0``: in the consumer's thread).

    An exception raised by ``load`` (or by iterating ``items``) is raised to the consumer when
    it reaches that item; items after it are not loaded.
    """
    if ahead < 0:
        raise ValueError(f"ahead must be >= 0, but got {ahead}")
    if ahead == 0:
        for item in items:
            yield item, load(item)
        return
    results: queue.Queue[_Result[Item, Loaded] | _Done] = queue.Queue(maxsize=ahead)
    stop = threading.Event()

    def put(entry: _Result[Item, Loaded] | _Done) -> bool:
        while not stop.is_set():
            try:
                results.put(entry, timeout=_POLL_S)
            except queue.Full:
                continue
            return True
        return False

    def produce() -> None:
        try:
            for item in items:
                if stop.is_set() or not put(_Result(item, load(item))):
                    return
        except BaseException as err:  # handed to the consumer, raised there
            put(_Done(err))
            return
        put(_Done(None))

    worker = threading.Thread(target=produce, name="peoplepose-prefetch", daemon=True)
    worker.start()
    try:
        while True:
            entry = results.get()
            if isinstance(entry, _Done):
                if entry.error is not None:
                    raise entry.error
                return
            yield entry.item, entry.loaded
    finally:
        stop.set()
        while True:  # free the producer if it waits to put
            try:
                results.get_nowait()
            except queue.Empty:
                break
        worker.join()
