"""NoCatchUp: after a stall, a hardware diagram's clock pauses instead of racing to catch up."""

import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus, LeafSystem

from rmini_drake.simulation import realtime_pacing
from rmini_drake.simulation.realtime_pacing import NoCatchUp

STALL_S = 0.3


class StallsOnce(LeafSystem):
    """No ports; a 10 ms periodic update that sleeps STALL_S once, at 0.2 s (a long plan)."""

    def __init__(self):
        super().__init__()
        self.stalled = False
        self.DeclarePeriodicUnrestrictedUpdateEvent(0.01, 0.0, self._tick)

    def _tick(self, context, state):
        if not self.stalled and context.get_time() >= 0.2:
            self.stalled = True
            time.sleep(STALL_S)
        return EventStatus.Succeeded()


def _run(pace: bool):
    """(sim time, wall time) after each chunk, and the pacer (None when not pacing)."""
    builder = DiagramBuilder()
    builder.AddSystem(StallsOnce())
    simulator = Simulator(builder.Build())
    simulator.set_target_realtime_rate(1.0)
    simulator.Initialize()
    lines = []
    pacer = NoCatchUp(simulator, rate=1.0, report=lines.append) if pace else None
    began, samples, t = time.perf_counter(), [], 0.0
    while t < 0.8 - 1e-9:
        t += realtime_pacing.CHUNK_S
        simulator.AdvanceTo(t)
        if pacer is not None:
            pacer.after_chunk()
        samples.append((t, time.perf_counter() - began))
    return samples, pacer, lines


def _fastest_sim_advance_over(samples, wall_window: float) -> float:
    """The most sim time covered in any `wall_window` of wall time after the stall."""
    after = [(s, w) for s, w in samples if s > 0.21]
    best = 0.0
    for i, (s0, w0) in enumerate(after):
        for s1, w1 in after[i + 1:]:
            if w1 - w0 <= wall_window:
                best = max(best, s1 - s0)
    return best


def test_without_pacing_the_simulator_races_to_make_up_a_stall():
    samples, _, _ = _run(pace=False)
    assert _fastest_sim_advance_over(samples, 0.1) > 0.2  # the check below can fail


def test_after_a_stall_the_paced_clock_pauses_and_then_runs_at_real_time():
    samples, pacer, lines = _run(pace=True)
    assert _fastest_sim_advance_over(samples, 0.1) < 0.1 + realtime_pacing.MAX_LAG_S + realtime_pacing.CHUNK_S
    assert pacer.pauses >= 1 and pacer.paused_s > STALL_S - 0.05  # a busy machine may add its own
    assert len(lines) == 1 and "behind real time" in lines[0]
    assert "rather than catch up" in pacer.summary()
