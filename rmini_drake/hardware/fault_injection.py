"""Seeded fault injection for the emulated arm's serial link: drop, duplicate, bit flips, delay.

Faults act on whole frames (the bytes up to and including a 0x00), in either direction.
A `FrameMangler` decides per frame, from its own seeded random generator, whether to drop
it, flip one random bit in it (delimiter included, so frames can also merge or split),
or send it twice, and holds every frame for `delay` seconds. It counts what it did, so a
test can compare what was injected with what the receiver rejected.
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass


@dataclass(frozen=True)
class LinkFaults:
    """Per-frame probabilities and a fixed one-way delay [s]; all zero is a clean link."""

    drop: float = 0.0
    duplicate: float = 0.0
    bit_flips: float = 0.0
    delay: float = 0.0


@dataclass
class InjectionCounters:
    frames: int = 0
    dropped: int = 0
    duplicated: int = 0
    corrupted: int = 0


class FrameSplitter:
    """Cuts a byte stream into frames ending with 0x00 (a partial frame is kept for later)."""

    def __init__(self):
        self._partial = bytearray()

    def feed(self, data: bytes) -> list[bytes]:
        frames = []
        start = 0
        while (end := data.find(0, start)) >= 0:
            self._partial += data[start:end + 1]
            frames.append(bytes(self._partial))
            self._partial.clear()
            start = end + 1
        self._partial += data[start:]
        return frames


class FrameMangler:
    """Applies LinkFaults to frames; `push` now, `pop_due` later (after the delay)."""

    def __init__(self, faults: LinkFaults, rng: random.Random):
        self.faults = faults
        self.rng = rng
        self.counters = InjectionCounters()
        self._line: deque[tuple[float, bytes, bool]] = deque()

    def push(self, frame: bytes, now: float) -> None:
        self.counters.frames += 1
        f, rng = self.faults, self.rng
        if f.drop and rng.random() < f.drop:
            self.counters.dropped += 1
            return
        corrupted = False
        if f.bit_flips and rng.random() < f.bit_flips:
            data = bytearray(frame)
            bit = rng.randrange(len(data) * 8)
            data[bit // 8] ^= 1 << (bit % 8)
            frame, corrupted = bytes(data), True
            self.counters.corrupted += 1
        copies = 1
        if f.duplicate and rng.random() < f.duplicate:
            copies = 2
            self.counters.duplicated += 1
        for _ in range(copies):
            self._line.append((now + f.delay, frame, corrupted))

    def pop_due(self, now: float) -> list[tuple[bytes, bool]]:
        """Frames whose delay has passed, as (bytes, corrupted)."""
        out = []
        while self._line and self._line[0][0] <= now:
            _, frame, corrupted = self._line.popleft()
            out.append((frame, corrupted))
        return out

