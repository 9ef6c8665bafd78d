"""Wall-clock seconds per stage of the processing job, each second counted in exactly one stage.

The job's stages are nested generators (decoding inside admission inside the recognizer's feed), so timing
each one inclusively would count the inner stages twice. :class:`StageClock` keeps a stack of open stages and
charges every interval to the innermost one: time spent pulling a frame out of the decoder is ``decode``,
the rest of admitting it is ``admission``.
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import TypeVar

T = TypeVar("T")


class StageClock:
    """Exclusive wall-clock seconds per stage name.

    Parameters
    ----------
    clock
        Seconds counter (injected in tests); default :func:`time.perf_counter`.

    Notes
    -----
    Each open stage remembers when it started and how long its nested stages took; on closing, its own time
    is ``elapsed - nested`` and its whole ``elapsed`` is added to its parent's ``nested``. So the seconds of
    all stages add up to the time spent inside any of them, with no interval counted twice.
    """

    def __init__(self, clock: Callable[[], float] = time.perf_counter) -> None:
        self._clock = clock
        self._stack: list[list[float]] = []  # [start, nested seconds] per open stage
        self._seconds: defaultdict[str, float] = defaultdict(float)

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Charge the time inside the ``with`` block (less nested stages) to ``name``."""
        entry = [self._clock(), 0.0]
        self._stack.append(entry)
        try:
            yield
        finally:
            self._stack.pop()
            elapsed = self._clock() - entry[0]
            self._seconds[name] += elapsed - entry[1]
            if self._stack:
                self._stack[-1][1] += elapsed

    def timed(self, items: Iterable[T], name: str) -> Iterator[T]:
        """Yield ``items``, charging the time spent producing each one to ``name``."""
        it = iter(items)
        while True:
            with self.stage(name):
                try:
                    item = next(it)
                except StopIteration:
                    return
            yield item

    def add(self, name: str, seconds: float) -> None:
        """Add seconds measured elsewhere (e.g. in a worker process) to ``name``."""
        self._seconds[name] += seconds

    def seconds(self) -> dict[str, float]:
        """Seconds per stage so far."""
        return dict(self._seconds)
