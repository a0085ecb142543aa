"""`rmini obstacle-tracker SCENARIO`: stands in for a real obstacle tracker on the hardware path.

A process of its own that publishes the scenario's scripted moving-obstacle positions on
`perception.channel` (RMINI_OBSTACLES, `drake.lcmt_drake_signal`; the contract is in
`rmini_drake/lcm_conventions.py`) at `perception.rate_hz`, with the perception block's
Gaussian noise, dropout (drawn as the ObstacleSensor draws them: seeded by seed, obstacle
and sample index) and latency (a sample is published `latency_s` after its sample time).
A diagram run with `perception.source: lcm` takes them as its obstacle measurements.

The sample times are on the diagram's clock: the tracker follows it from the `utime` of
the diagram's commands on the hardware command channel (sim time in µs, at 100 Hz), and
publishes nothing until it has heard one. Each sample's message lists the obstacles
present at that time (none before they appear: an empty message is the tracker's heartbeat).
"""

from __future__ import annotations

import signal
import sys
import time
from collections import deque
from pathlib import Path

import numpy as np

from rmini_drake.errors import RminiUserError


def add_parser(subparsers):
    parser = subparsers.add_parser(
        "obstacle-tracker", help="publish a scenario's obstacle positions over LCM, as a tracker would",
        description="Publishes the scenario's scripted moving-obstacle positions (with perception noise, "
                    "dropout and latency) on perception.channel at perception.rate_hz, timed by the "
                    "diagram's command clock: the stand-in for a real tracker with perception.source: lcm.")
    parser.add_argument("scenario", type=Path)
    parser.add_argument("--lcm-url", default=None, help="override hardware.lcm_url (the diagram's and driver's)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario value, as `rmini run --set` does; repeatable")
    parser.add_argument("--duration", type=float, default=None, help="exit after this many wall seconds")
    parser.add_argument("--seed", type=int, default=None, help="noise/dropout seed (default planner.seed)")
    parser.set_defaults(func=run)


class DiagramClock:
    """The diagram's time, from the utime of its latest new command plus the wall time since."""

    def __init__(self):
        self._utime = None
        self._heard_at = 0.0

    def heard(self, utime: int, now: float) -> None:
        if utime != self._utime:
            self._utime, self._heard_at = utime, now

    def now(self, wall: float) -> float | None:
        return None if self._utime is None else self._utime * 1e-6 + (wall - self._heard_at)


def scripted_positions(obstacles, t: float, perception, *, seed: int, index: int) -> dict:
    """{name: measured xyz} of the obstacles present at t, with noise, dropped ones left out."""
    positions = {}
    for k, obstacle in enumerate(obstacles):
        sample = obstacle.motion.sample(t)
        if not sample.present:
            continue
        rng = np.random.default_rng([seed, k, index])
        if rng.random() < perception.dropout:
            continue
        noise = rng.normal(0.0, perception.noise_std_m, 3) if perception.noise_std_m > 0 else np.zeros(3)
        positions[obstacle.name] = sample.position + noise
    return positions


def run(args) -> int:
    from drake import lcmt_panda_command

    from rmini_drake.hardware import lcm_bridge
    from rmini_drake.lcm_conventions import COMMAND_CHANNEL, DEFAULT_LCM_URL, validate_lcm_url
    from rmini_drake.predictive.lcm_tracker import tracker_message
    from rmini_drake.scenario.loader import load_scenario
    from rmini_drake.scenario.overlay import parse_assignments

    if args.duration is not None and not (np.isfinite(args.duration) and args.duration > 0):
        raise RminiUserError(f"--duration must be a positive number of seconds, got {args.duration}")
    scenario = load_scenario(args.scenario, overrides=parse_assignments(args.set or []))
    spec = scenario.spec
    hardware = spec.hardware
    url = args.lcm_url or (hardware.lcm_url if hardware is not None else DEFAULT_LCM_URL)
    validate_lcm_url(url)
    command_channel = hardware.command_channel if hardware is not None else COMMAND_CHANNEL
    perception = spec.perception
    seed = spec.planner.seed if args.seed is None else args.seed
    obstacles = list(scenario.moving_obstacles)
    if not obstacles:
        raise RminiUserError(f"{args.scenario}: moving_obstacles: none to track")
    lcm = lcm_bridge.open_lcm(url)
    clock = DiagramClock()
    lcm.Subscribe(command_channel, lambda data: clock.heard(lcmt_panda_command.decode(data).utime,
                                                            time.monotonic()))
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))
    print(f"rmini obstacle-tracker: {', '.join(o.name for o in obstacles)} on {perception.channel} at "
          f"{perception.rate_hz:g} Hz (noise {perception.noise_std_m:g} m, latency {perception.latency_s:g} s, "
          f"dropout {perception.dropout:g}); LCM {url}; clock: {command_channel} utime", flush=True)
    period = 1.0 / perception.rate_hz
    began = time.monotonic()
    pending: deque = deque()  # (publish at [diagram time], message)
    next_index = None
    published = 0
    try:
        while not stop and (args.duration is None or time.monotonic() - began < args.duration):
            lcm.HandleSubscriptions(0)
            t = clock.now(time.monotonic())
            if t is not None:
                if next_index is None or t < (next_index - 1) * period - 1.0:  # first, or the diagram restarted
                    next_index, pending = int(np.ceil(max(t, 0.0) / period)), deque()
                while next_index * period <= t:  # a late wake-up samples each missed time (none skipped)
                    sample_time = next_index * period
                    positions = scripted_positions(obstacles, sample_time, perception, seed=seed, index=next_index)
                    message = tracker_message(positions, max(sample_time, 1e-6))
                    pending.append((sample_time + perception.latency_s, message))
                    next_index += 1
                while pending and pending[0][0] <= t:
                    lcm.Publish(perception.channel, pending.popleft()[1].encode())
                    published += 1
            time.sleep(0.001)
    except KeyboardInterrupt:
        pass
    print(f"rmini obstacle-tracker: {published} messages published", file=sys.stderr, flush=True)
    return 0
