"""Hardware-path benchmark: emulated arm + driver as real processes, measured end to end.

    python tools/hardware_bench.py [--seconds 10] [--bauds 115200,1000000] [--output DIR]

It measures, on this machine:
* round-trip latency LCM command -> driver -> serial -> emulated arm -> serial -> driver ->
  LCM status: each command carries a unique target, and the round trip ends when a status
  reports that target as acknowledged by the arm (`joint_position_desired`);
* the driver's achieved loop rate, the status rate seen by the LCM peer, the serial round
  trip and the CPU share of the driver and the emulator;
* fault reactions: arm holding after the LCM peer is killed (command expiry), arm watchdog
  latched after the driver is killed, link loss reported after the pty closes;
* frames rejected (and corrupted frames accepted: must be 0) under seeded bit flips;
* the machine's own timer noise (a bare 10 ms sleep loop), to read the tails against.
It prints a report and writes JSON (and the text) to --output. It is a benchmark, not a
test: nothing here asserts.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

# The process harness is the hardware tests' (tests/hardware/harness.py): this tool runs
# the same real processes the tests do.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "hardware"))
from harness import (  # noqa: E402
    LcmPeer,
    ProcessGroup,
    ensure_multicast_route,
    mode_is,
    unique_lcm_url,
)

from rmini_drake.lcm_conventions import RobotMode  # noqa: E402

GUARD = ("--startup-guard", "0.2")


def _percentiles(values, scale=1.0) -> dict:
    if not values:
        return {"n": 0}
    v = np.sort(np.asarray(values, dtype=float)) * scale
    return {"n": int(v.size), "median": float(np.median(v)), "p90": float(np.percentile(v, 90)),
            "p99": float(np.percentile(v, 99)), "max": float(v[-1]), "min": float(v[0])}


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def timer_noise(seconds: float = 3.0, period: float = 0.01) -> dict:
    """How late a bare `time.sleep(period)` wakes up here: the floor under every tail below."""
    late = []
    end = time.monotonic() + seconds
    while (start := time.monotonic()) < end:
        time.sleep(period)
        late.append(time.monotonic() - start - period)
    return _percentiles(late, 1e3)


def _start(procs, url, emulator_args=(), driver_args=()):
    arm = procs.emulator(*emulator_args)
    peer = LcmPeer(url)
    driver = procs.driver(arm.path, url, *GUARD, *driver_args)
    first = peer.wait_for_status(timeout=30.0)
    if first is None:
        raise RuntimeError(f"the driver never published a status: {driver.stderr[-3:]}")
    return arm, driver, peer, list(first.joint_position)


def latency_phase(seconds: float, baud: int, emulator_args=(), rate: float = 67.0,
                  driver_rate: float = 100.0) -> dict:
    """Unique targets at `rate` Hz (not a divisor of the loop rate, so phases spread)."""
    url = unique_lcm_url()
    with ProcessGroup() as procs:
        arm, driver, peer, q0 = _start(procs, url, ("--baud", str(baud), *emulator_args),
                                       ("--baud", str(baud), "--rate", str(driver_rate)))
        peer.stream(q0, 0.4)  # past the start-up guard, tracking
        sent: dict[int, float] = {}
        latencies = []
        statuses_before = len(peer.statuses)
        cpu0 = {p.name: _cpu_seconds(p.proc.pid) for p in (driver, arm)}
        t0 = time.monotonic()
        next_send, k, seen = t0, 0, len(peer.statuses)
        while (now := time.monotonic()) < t0 + seconds:
            if now >= next_send:
                k += 1
                q = list(q0)
                q[0] = q0[0] + 1e-5 * (k % 500)
                key = round(q[0] * 1e7)
                sent[key] = time.monotonic()
                peer.publish_command(q)
                next_send += 1.0 / rate
            peer.lcm.HandleSubscriptions(1)
            for received in peer.statuses[seen:]:
                key = round(received.message.joint_position_desired[0] * 1e7)
                if key in sent:
                    latencies.append(received.t - sent.pop(key))
            seen = len(peer.statuses)
            for key in [key for key, t in sent.items() if now - t > 1.0]:
                del sent[key]  # superseded before the driver's tick, or lost: not a round trip
        elapsed = time.monotonic() - t0
        cpu = {name: (_cpu_seconds(p.proc.pid) - cpu0[name]) / elapsed for name, p in
               (("driver", driver), ("emulator", arm))}
        diags = [d for t, d in peer.diags if t0 + 1.0 <= t <= t0 + seconds]
        statuses = len(peer.statuses) - statuses_before
        result = {
            "baud": baud, "driver_rate_hz": driver_rate, "commands_sent": k,
            "round_trips_matched": len(latencies),
            "latency_ms": _percentiles(latencies, 1e3),
            "driver_loop_rate_hz": _percentiles([d["loop_rate_hz"] for d in diags]),
            "driver_status_rate_hz": _percentiles([d["status_rate_hz"] for d in diags]),
            "peer_status_rate_hz": statuses / elapsed,
            "serial_round_trip_ms": _percentiles([d["round_trip_ms"] for d in diags
                                                  if d["round_trip_ms"] >= 0]),
            "tick_late_max_ms": _percentiles([d["tick_late_max_ms"] for d in diags]),
            "loop_overruns": diags[-1]["loop_overruns"] if diags else None,
            "cpu_share_of_one_core": cpu,
        }
        if emulator_args:
            result["driver_diag"] = {k: v for k, v in diags[-1].items()} if diags else {}
            arm.stop()
            result["emulator_stats"] = arm.last_stats()
        return result


def peer_kill_phase(repeats: int) -> dict:
    """Kill the LCM command source; time until the arm holds (command expiry 100 ms)."""
    url = unique_lcm_url()
    reactions = []
    with ProcessGroup() as procs:
        arm, driver, peer, q0 = _start(procs, url)
        for _ in range(repeats):
            source = procs.peer(url, "--amplitude", "0.03", "--frequency", "1")
            if not source.wait_streaming(20.0):
                continue
            started = time.monotonic()
            if arm.wait_for_event(mode_is("tracking"), 5.0, after=started - 0.5) is None:
                source.stop()
                continue
            time.sleep(0.3)
            killed = source.kill()
            hold = arm.wait_for_event(mode_is("holding"), 2.0, after=killed)
            if hold is not None:
                reactions.append(hold["t"] - killed)
    return {"command_expiry_ms": 100, "hold_after_peer_killed_ms": _percentiles(reactions, 1e3)}


def driver_kill_phase(repeats: int) -> dict:
    """Kill the driver (SIGKILL); time until the arm's watchdog latches (200 ms)."""
    url = unique_lcm_url()
    reactions, since_command = [], []
    with ProcessGroup() as procs:
        arm = procs.emulator()
        peer = LcmPeer(url)
        source = procs.peer(url, "--amplitude", "0.03", "--frequency", "1")
        for _ in range(repeats):
            peer.pump(0.2)  # drain: a subscription keeps the dead driver's last status queued
            started_us = time.time() * 1e6
            driver = procs.driver(arm.path, url, *GUARD)
            status = peer.wait_for_status(lambda s, since=started_us: s.utime > since, timeout=30.0)
            if status is None:
                continue
            for _attempt in range(3):  # the previous round's watchdog: reset at the current pose
                if status is None or status.robot_mode != RobotMode.kReflex:
                    break
                peer.publish_reset(list(status.joint_position))
                status = peer.wait_for_status(
                    lambda s: s.robot_mode != RobotMode.kAutomaticErrorRecovery, 1.0)
            started = time.monotonic()
            if arm.wait_for_event(mode_is("tracking"), 5.0, after=started - 0.2) is None:
                driver.kill()
                continue
            time.sleep(0.3)
            killed = driver.kill()
            fault = arm.wait_for_event(mode_is("fault"), 2.0, after=killed)
            if fault is not None:
                reactions.append(fault["t"] - killed)
                since_command.append(fault["since_command_ms"])
        source.stop()
    return {"arm_watchdog_ms": 200, "latch_after_driver_killed_ms": _percentiles(reactions, 1e3),
            "arm_clock_since_last_command_ms": _percentiles(since_command)}


def link_loss_phase() -> dict:
    """Close the pty (cable pulled); time until the LCM peer hears robot_mode kOther."""
    url = unique_lcm_url()
    with ProcessGroup() as procs:
        arm, driver, peer, q0 = _start(procs, url, ("--disconnect-after", "2.0"))
        deadline = time.monotonic() + 6.0
        disconnect = None
        while disconnect is None and time.monotonic() < deadline:
            peer.stream(q0, 0.05)
            disconnect = arm.wait_for_event(lambda e: e["event"] == "disconnect", 0.0)
        peer.stream(q0, 0.5)
        lost = [s for s in peer.statuses if disconnect and s.t > disconnect["t"]
                and s.message.robot_mode == RobotMode.kOther]
        if not lost:
            return {"link_lost_reported_ms": None}
        return {"link_lost_reported_ms": 1e3 * (lost[0].t - disconnect["t"])}


def run_benchmark(seconds: float, bauds: list[int], repeats: int, bit_flips: float, seed: int,
                  driver_rate: float = 100.0) -> dict:
    ok, reason = ensure_multicast_route()
    if not ok:
        raise SystemExit(f"bench: {reason}")
    report = {"machine": {"cpus": os.cpu_count(), "sleep_10ms_wakes_late_ms": timer_noise()}}
    report["latency"] = [latency_phase(seconds, baud, driver_rate=driver_rate) for baud in bauds]
    report["peer_kill"] = peer_kill_phase(repeats)
    report["driver_kill"] = driver_kill_phase(max(1, repeats // 2 + 1))
    report["link_loss"] = link_loss_phase()
    flips = latency_phase(seconds, bauds[0], ("--bit-flips", str(bit_flips), "--seed", str(seed)),
                          driver_rate=driver_rate)
    stats, diag = flips.pop("emulator_stats") or {}, flips.pop("driver_diag")
    flips["bit_flip_probability_per_frame"] = bit_flips
    flips["seed"] = seed
    flips["arm_side"] = {"frames_corrupted_on_the_way_in": stats.get("rx_injected", {}).get("corrupted"),
                         "frames_rejected": stats.get("rx", {}).get("rejected"),
                         "corrupted_frames_accepted": stats.get("rx_corrupted_accepted"),
                         "rejected_by_reason": {k: v for k, v in stats.get("rx", {}).items()
                                                if k not in ("frames_ok", "empty", "lost", "rejected") and v}}
    reasons = ("crc_error", "cobs_error", "bad_length", "unexpected_type", "unknown_type", "bad_field",
               "oversize", "duplicate", "out_of_order")
    flips["driver_side"] = {"frames_corrupted_on_the_way_out": stats.get("tx_injected", {}).get("corrupted"),
                            "frames_sent_by_arm": stats.get("tx_frames"),
                            "frames_accepted": diag.get("frames_ok"),
                            "frames_rejected": diag.get("frames_rejected"),
                            "rejected_by_reason": {r: diag.get(r) for r in reasons if diag.get(r)},
                            "command_success_rate": diag.get("command_success_rate")}
    report["bit_flips"] = flips
    return report


def _fmt(p: dict, unit: str = "ms") -> str:
    if not p or not p.get("n"):
        return "n/a"
    return f"median {p['median']:.1f} {unit}, p99 {p['p99']:.1f}, max {p['max']:.1f} (n={p['n']})"


def format_report(r: dict) -> str:
    lines = ["r_mini hardware path benchmark (driver + emulated arm as processes, udpm:// LCM, pty)"]
    noise = _fmt(r["machine"]["sleep_10ms_wakes_late_ms"])
    lines.append(f"  machine: {r['machine']['cpus']} CPUs; a bare time.sleep(0.01) wakes late by {noise}")
    for lat in r["latency"]:
        cpu = lat["cpu_share_of_one_core"]
        lines += [
            f"  at {lat['baud']} baud, driver --rate {lat['driver_rate_hz']:g}:",
            f"    LCM command -> arm -> LCM status round trip: {_fmt(lat['latency_ms'])}; "
            f"{lat['round_trips_matched']}/{lat['commands_sent']} commands matched",
            f"    serial round trip (COMMAND -> STATUS): {_fmt(lat['serial_round_trip_ms'])}",
            f"    driver loop rate: {_fmt(lat['driver_loop_rate_hz'], 'Hz')}",
            f"    status rate: driver {_fmt(lat['driver_status_rate_hz'], 'Hz')}; "
            f"heard by the peer {lat['peer_status_rate_hz']:.1f} Hz",
            f"    CPU: driver {100 * cpu['driver']:.0f} %, emulator {100 * cpu['emulator']:.0f} % "
            f"of one core; loop overruns {lat['loop_overruns']}",
        ]
    dk = r["driver_kill"]
    ll = r["link_loss"]["link_lost_reported_ms"]
    lines += [
        f"  peer killed -> arm holding (expiry 100 ms): {_fmt(r['peer_kill']['hold_after_peer_killed_ms'])}",
        f"  driver killed -> arm watchdog latched (200 ms): {_fmt(dk['latch_after_driver_killed_ms'])}",
        f"    arm clock from its last command to the latch: {_fmt(dk['arm_clock_since_last_command_ms'])}",
        f"  pty closed -> peer hears robot_mode kOther: {'n/a' if ll is None else f'{ll:.1f} ms'}",
    ]
    bf = r["bit_flips"]
    a, d = bf["arm_side"], bf["driver_side"]
    lines += [
        f"  {100 * bf['bit_flip_probability_per_frame']:.0f} % of frames with a flipped bit "
        f"(seed {bf['seed']}, {bf['baud']} baud):",
        f"    arm: {a['frames_corrupted_on_the_way_in']} corrupted in, {a['frames_rejected']} rejected "
        f"{a['rejected_by_reason']}, corrupted accepted: {a['corrupted_frames_accepted']}",
        f"    driver: {d['frames_corrupted_on_the_way_out']} of {d['frames_sent_by_arm']} corrupted out, "
        f"{d['frames_rejected']:.0f} rejected {d['rejected_by_reason']}, {d['frames_accepted']:.0f} accepted",
        f"    command success rate {d['command_success_rate']:.2f}; round trip {_fmt(bf['latency_ms'])}",
    ]
    return "\n".join(lines)


def write_report(report: dict, output: Path) -> Path:
    output.mkdir(parents=True, exist_ok=True)
    path = output / "hardware_bench.json"
    path.write_text(json.dumps(report, indent=2) + "\n")
    (output / "hardware_bench.txt").write_text(format_report(report) + "\n")
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0,
                        help="length of each latency phase (default 10)")
    parser.add_argument("--bauds", default="115200,1000000",
                        help="serial rates to measure (default 115200,1000000)")
    parser.add_argument("--repeats", type=int, default=5, help="fault-reaction repetitions (default 5)")
    parser.add_argument("--bit-flips", type=float, default=0.2,
                        help="per-frame flip probability (default 0.2)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--driver-rate", type=float, default=100.0, help="the driver's --rate (default 100)")
    parser.add_argument("--output", type=Path, default=Path("results/bench_hardware"))
    args = parser.parse_args(argv)
    bauds = [int(b) for b in args.bauds.split(",") if b]
    started = time.monotonic()
    report = run_benchmark(args.seconds, bauds, args.repeats, args.bit_flips, args.seed, args.driver_rate)
    report["wall_time_s"] = time.monotonic() - started
    report["settings"] = vars(args) | {"output": str(args.output)}
    print(format_report(report))
    print(f"wrote {write_report(report, args.output)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
