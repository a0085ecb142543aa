"""Real-time pacing for a diagram that drives the physical arm: pause, never catch up.

Drake's Simulator, at a target real-time rate, sleeps when it runs ahead of the wall clock
and runs flat out when it falls behind. Simulated, that catch-up is harmless. On the arm it
is not: after a stall of the diagram (a long plan inside an update, or a busy CPU) the
trajectory's next half second would be published within milliseconds, the newest command
lands far from where the arm is, and the driver rejects it as a jump and latches a fault
(reproduced: a 0.5 s SIGSTOP of `rmini run --hardware` mid-leg -> JUMP, joint 1 0.305 rad).
So on hardware, once the diagram is more than `MAX_LAG_S` behind, its clock is re-anchored to
now (`Simulator.ResetStatistics`, which resets the pacing reference): sim time pauses for the
stall instead, the driver holds the arm meanwhile (its commands went stale), and the plan
resumes where it stopped, continuous.
"""

from __future__ import annotations

import sys
import time

# Behind by less than this, catching up is left to the Simulator: the burst is then at most
# this much trajectory, far inside the driver's 0.3 rad jump threshold at the joint limits.
MAX_LAG_S = 0.05
# Chunk length on hardware: the lag is checked between chunks, so a catch-up burst is at most
# a chunk plus MAX_LAG_S of trajectory.
CHUNK_S = 0.01


class NoCatchUp:
    """Call `after_chunk()` after each `Simulator.AdvanceTo`; `paused_s` is the wall time dropped."""

    def __init__(self, simulator, *, rate: float, report=None):
        self._simulator = simulator
        self._rate = rate
        self._report = report or (lambda line: print(line, file=sys.stderr))
        self.pauses = 0
        self.paused_s = 0.0
        self._anchor()

    def _anchor(self) -> None:
        self._wall0 = time.perf_counter()
        self._sim0 = self._simulator.get_context().get_time()

    def lag_s(self) -> float:
        """Seconds the diagram's clock is behind the wall clock since the last anchor."""
        sim_elapsed = self._simulator.get_context().get_time() - self._sim0
        return (time.perf_counter() - self._wall0) - sim_elapsed / self._rate

    def after_chunk(self) -> None:
        lag = self.lag_s()
        if lag <= MAX_LAG_S:
            return
        self._simulator.ResetStatistics()
        self._anchor()
        self.pauses += 1
        self.paused_s += lag
        if self.pauses == 1:
            self._report(f"rmini: the diagram fell {lag:.2f} s behind real time at "
                         f"{self._simulator.get_context().get_time():.2f} s (a long plan or a busy CPU): its "
                         "clock paused for it rather than rush the arm to catch up (said once; total at the end)")

    def summary(self) -> str | None:
        if not self.pauses:
            return None
        return (f"rmini: the diagram's clock paused {self.pauses} time(s), {self.paused_s:.2f} s in all, "
                "rather than catch up with real time")
