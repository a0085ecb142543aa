"""A memo that keeps only its newest entries.

The predictive mode and the leg planner remember answers that are costly to compute and
often asked again (Toppra timings, planned routes, sweep distances, an obstacle's region),
keyed by what they were computed from. A long run asks for an unbounded number of keys, so
each memo keeps its `size` newest entries and forgets the oldest first (a dict keeps
insertion order). A hit does not refresh an entry: these memos are read in bursts right
after they are filled, so first-in-first-out serves them as well as least-recently-used.
"""

from __future__ import annotations

from typing import Callable, Generic, Hashable, TypeVar

V = TypeVar("V")


class NewestFirstMemo(Generic[V]):
    """compute() once per key; at most `size` keys kept, the oldest forgotten first."""

    def __init__(self, size: int):
        if size < 1:
            raise ValueError(f"a memo must keep at least one entry, not {size}")
        self._size = size
        self._entries: dict[Hashable, V] = {}

    def get(self, key: Hashable, compute: Callable[[], V]) -> V:
        """The value remembered for key, or compute()'s, which is then remembered.

        If compute() raises, nothing is remembered (a caller that wants a failure remembered
        returns it as a value)."""
        try:
            return self._entries[key]
        except KeyError:
            pass
        value = compute()
        if len(self._entries) >= self._size:
            del self._entries[next(iter(self._entries))]
        self._entries[key] = value
        return value

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._entries
