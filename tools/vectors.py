"""Shared protocol test vectors: hardware/test_vectors.json and the C header generated from it.

`python tools/vectors.py` regenerates both files; a test fails if the
committed files differ from what this module generates. The Python tests
(tests/hardware/test_vectors.py) and the C host test (hardware/firmware/test/) check the
same bytes: CRC and COBS cases, fixed-point rounding, one frame per message kind, frames
that must be rejected (each with the counter it lands in), a sequence-number stream, and
a scenario replayed through the arm-side state machine (watchdog, hold, limit, reset).
The C header is rendered from the JSON text, not from Python objects, so the two cannot
drift apart silently.
"""

from __future__ import annotations

import argparse
import json
import random
from pathlib import Path

from rmini_drake.hardware import cobs
from rmini_drake.hardware.arm_firmware import ArmConfig, ArmFirmware
from rmini_drake.hardware.crc import crc16_ccitt_false
from rmini_drake.hardware.protocol import (
    ARM_ACCEPTS,
    HOST_ACCEPTS,
    INT32_MAX,
    Capability,
    Command,
    CommandFlag,
    DecoderCounters,
    Hello,
    Info,
    Status,
    StatusFlag,
    StreamDecoder,
    encode_frame,
    encode_payload,
    to_micro,
)
from rmini_drake.robot_description import load_robot_description

REPO_ROOT = Path(__file__).resolve().parent.parent  # a tool of the checkout
VECTORS_JSON = REPO_ROOT / "hardware" / "test_vectors.json"
VECTORS_HEADER = REPO_ROOT / "hardware" / "firmware" / "test" / "test_vectors.h"

_RECEIVERS = {"arm": ARM_ACCEPTS, "host": HOST_ACCEPTS}


def _hex(data: bytes) -> str:
    return data.hex()


def _crc_cases() -> list[dict]:
    rng = random.Random(7)
    inputs = [b"", b"123456789", b"\x00", b"\xff", b"\x00" * 8, bytes(range(256)),
              bytes(rng.randrange(256) for _ in range(65))]
    return [{"input": _hex(d), "crc": crc16_ccitt_false(d)} for d in inputs]


def _cobs_cases() -> list[dict]:
    rng = random.Random(11)
    inputs = [b"", b"\x00", b"\x00\x00", b"\x11\x22\x00\x33", b"\x11\x22\x33\x44",
              b"\x11\x00\x00\x00", bytes(range(1, 255)), bytes(range(0, 255)), bytes(range(1, 256)),
              bytes(range(2, 256)) + b"\x00", bytes(range(3, 256)) + b"\x00\x01",
              bytes(rng.choice([0, 0, 1, 0xFF, rng.randrange(256)]) for _ in range(300))]
    return [{"decoded": _hex(d), "encoded": _hex(cobs.encode(d))} for d in inputs]


def _fixed_point_cases() -> list[dict]:
    values = [0.0, -0.0, 1e-6, -1e-6, 5e-7, -5e-7, 1.5e-6, 2.5e-6, -2.5e-6, 4.999999e-7,
              3.141592653589793, -3.141592653589793, 1.5707963267948966, 4.17159265,
              2147.483647, 2147.4836475, 3000.0, -3000.0, 1e-7, 123.4567895, -0.0000015]
    return [{"value": v, "value_hex": float(v).hex(), "micro": to_micro(v)} for v in values]


def _fields(message) -> dict:
    skip = {"seq", "time_us"}
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(message).items() if k not in skip}


def _message_cases() -> list[dict]:
    messages = {
        "hello": Hello(seq=0, time_us=1000),
        "info_encoderless": Info(seq=1, time_us=0x89ABCDEF, capabilities=int(Capability.ENCODERLESS),
                                 watchdog_ms=200, firmware="rmini-c"),
        "command_track": Command(seq=42, time_us=123456, flags=0,
                                 position_urad=(0, 1570796, 3141593, -1, 3141593, -3141593)),
        "command_reset_extremes": Command(seq=65535, time_us=0xFFFFFFFF, flags=int(CommandFlag.RESET_FAULT),
                                          position_urad=(INT32_MAX, -INT32_MAX, -2**31, 255, 256, 0)),
        "command_hold": Command(seq=7, time_us=0, flags=int(CommandFlag.HOLD), position_urad=(0,) * 6),
        "status_tracking": Status(seq=300, time_us=5_000_000, ack_seq=42, mode=1,
                                  flags=int(StatusFlag.ACK_VALID), faults=0, rx_rejected=3,
                                  position_urad=(10, -20, 1570796, 0, 3141593, -7),
                                  velocity_urad_s=(0, 1200000, -1200000, 2000000, -1, 1)),
        "status_fault_estimated": Status(seq=0, time_us=0, ack_seq=0, mode=3,
                                         flags=int(StatusFlag.ESTIMATED), faults=0x0005,
                                         rx_rejected=65535, position_urad=(0,) * 6,
                                         velocity_urad_s=(0,) * 6),
    }
    cases = []
    for name, msg in messages.items():
        cases.append({"name": name, "type": msg.TYPE.name, "seq": msg.seq, "time_us": msg.time_us,
                      "fields": _fields(msg), "payload": _hex(encode_payload(msg)),
                      "frame": _hex(encode_frame(msg))})
    return cases


def _reframe(payload: bytes) -> bytes:
    return cobs.encode(payload) + b"\x00"


def _with_crc(data: bytes) -> bytes:
    return data + crc16_ccitt_false(data).to_bytes(2, "little")


def _counters_after(receiver: str, wire: bytes) -> tuple[int, dict]:
    decoder = StreamDecoder(_RECEIVERS[receiver])
    accepted = len(decoder.feed(wire))
    counters = decoder.counters.as_dict()
    del counters["rejected"]
    return accepted, counters


def _reject_cases() -> list[dict]:
    command = Command(seq=5, time_us=99, flags=0, position_urad=(1, 2, 3, 4, 5, 6))
    good = encode_payload(command)
    flipped = bytearray(good)
    flipped[10] ^= 0x04
    status = Status(seq=9, time_us=1, ack_seq=5, mode=1, flags=2, faults=0, rx_rejected=0,
                    position_urad=(0,) * 6, velocity_urad_s=(0,) * 6)
    bad_mode = bytearray(encode_payload(status)[:-2])
    bad_mode[9] = 7
    bad_flags = bytearray(good[:-2])
    bad_flags[7] = 0x04
    cases = {
        "crc_bit_flip": ("arm", _reframe(bytes(flipped))),
        "truncated": ("arm", _reframe(good[:-3])),
        "too_short": ("arm", _reframe(good[:5])),
        "cobs_code_past_end": ("arm", bytes([0x09, 0x11, 0x22, 0x00])),
        "unknown_type": ("arm", _reframe(_with_crc(b"\x33" + good[1:-2]))),
        "status_sent_to_arm": ("arm", encode_frame(status)),
        "command_sent_to_host": ("host", encode_frame(command)),
        "command_one_byte_long": ("arm", _reframe(_with_crc(good[:-2] + b"\x01"))),
        "command_unknown_flag": ("arm", _reframe(_with_crc(bytes(bad_flags)))),
        "status_unknown_mode": ("host", _reframe(_with_crc(bytes(bad_mode)))),
        "oversize": ("arm", bytes([0x01] * 200) + b"\x00" + encode_frame(command)),
        "longest_allowed_128_bytes": ("arm", bytes([0x01] * 128) + b"\x00"),
        "one_byte_too_long_129": ("arm", bytes([0x01] * 129) + b"\x00"),
        "empty_frames_are_ignored": ("arm", b"\x00\x00" + encode_frame(command)),
        "garbage_then_frame": ("arm", b"\x17\x42\x99" + b"\x00" + encode_frame(command)),
        "delimiter_lost_merges_two_frames": ("arm", encode_frame(command)[:-1] + encode_frame(command)),
    }
    out = []
    for name, (receiver, wire) in cases.items():
        accepted, counters = _counters_after(receiver, wire)
        out.append({"name": name, "receiver": receiver, "wire": _hex(wire), "accepted": accepted,
                    "counters": counters})
    return out


def _sequence_case() -> dict:
    def command(seq):
        return encode_frame(Command(seq=seq, time_us=seq * 10, flags=int(CommandFlag.HOLD),
                                    position_urad=(0,) * 6))
    frames = [command(10), command(11), command(11), command(9), command(13),  # dup, older, 1 lost
              encode_frame(Hello(seq=5, time_us=0)), command(6), command(5), command(65535 + 7),
              encode_frame(Hello(seq=65533, time_us=0)), command(65534), command(65535),
              command(0), command(1),  # the 16-bit seq wraps
              command(32769), command(32768)]  # half a cycle ahead counts as older; just under is newer
    decoder = StreamDecoder(ARM_ACCEPTS)
    steps = [{"wire": _hex(f), "accepted": bool(decoder.feed(f))} for f in frames]
    counters = decoder.counters.as_dict()
    del counters["rejected"]
    return {"receiver": "arm", "steps": steps, "counters": counters}


def _urad(values) -> list[int]:
    return [to_micro(v) for v in values]


def _scenario() -> dict:
    description = load_robot_description()
    config = ArmConfig(lower_urad=tuple(_urad(description.lower_limits)),
                       upper_urad=tuple(_urad(description.upper_limits)),
                       watchdog_us=200_000, status_interval_us=50_000, capabilities=0, firmware="vectors")
    home = _urad(description.configurations["home"])
    moved = [p + 1000 for p in home]
    far = [p + 50_000 for p in home]
    outside = list(home)
    outside[1] = config.upper_urad[1] + 1
    t0 = 2**32 - 150_000  # the µs clock wraps during the scenario

    def cmd(seq, flags, position):
        return encode_frame(Command(seq=seq, time_us=0, flags=flags, position_urad=tuple(position)))

    corrupted = bytearray(cmd(103, 0, far))
    corrupted[12] ^= 0x10
    hold = int(CommandFlag.HOLD)
    reset = int(CommandFlag.RESET_FAULT)
    # (op, time offset [µs], current position, bytes received, note)
    story = [
        ("init", 0, home, b"", "boot: IDLE at the power-on pose"),
        ("next_frame", 0, home, b"", "boot INFO, after one 0x00"),
        ("receive", 1_000, home, encode_frame(Hello(seq=99, time_us=0)), "HELLO: INFO owed"),
        ("next_frame", 1_000, home, b"", "INFO"),
        ("next_frame", 2_000, home, b"", "nothing due"),
        ("receive", 10_000, home, cmd(100, 0, far), "first COMMAND: TRACKING, watchdog armed"),
        ("next_frame", 10_000, home, b"", "STATUS after a COMMAND"),
        ("tick", 100_000, moved, b"", "within the watchdog"),
        ("next_frame", 100_000, moved, b"", "heartbeat STATUS (50 ms without one)"),
        ("receive", 120_000, moved, cmd(101, hold, far), "HOLD: target = current position"),
        ("receive", 130_000, far, cmd(102, hold, far), "HOLD again: target unchanged"),
        ("receive", 140_000, far, bytes(corrupted), "corrupted COMMAND: dropped, counted"),
        ("tick", 130_000 + 199_999, far, b"", "1 µs before the watchdog"),
        ("tick", 130_000 + 200_000, far, b"", "watchdog: FAULT, target = current position"),
        ("next_frame", 330_000, far, b"", "STATUS reports the fault and 1 rejected frame"),
        ("receive", 340_000, home, cmd(104, 0, home), "COMMAND in FAULT: acknowledged, not acted on"),
        ("receive", 350_000, home, cmd(105, reset, far), "RESET_FAULT: HOLDING at the current pose"),
        ("receive", 360_000, home, cmd(106, 0, outside), "COMMAND outside the joint limits: LIMIT"),
        ("receive", 370_000, home, cmd(107, reset, home), "RESET_FAULT"),
        ("receive", 380_000, home, cmd(107, 0, moved), "duplicate seq: dropped"),
        ("receive", 385_000, home, cmd(106, 0, moved), "older seq: dropped"),
        ("receive", 390_000, home, cmd(108, 0, moved), "COMMAND: TRACKING"),
        ("hardware_fault", 395_000, moved, b"", "board latches HARDWARE"),
        ("receive", 400_000, moved, cmd(109, reset | hold, moved), "RESET_FAULT with HOLD"),
        ("receive", 410_000, moved, cmd(110, hold, home), "HOLD"),
        ("tick", 410_000 + 200_000, moved, b"", "watchdog also guards HOLDING"),
        ("next_frame", 610_000, moved, b"", "STATUS"),
    ]
    velocity = [0, 1, -1, 1000, -1000, 0]
    firmware = None
    steps = []
    for op, offset, position, data, note in story:
        now = (t0 + offset) % 2**32
        step = {"op": op, "now_us": now, "position_urad": list(position), "note": note}
        if op == "init":
            firmware = ArmFirmware(config, now, position)
        elif op == "tick":
            firmware.tick(now, position)
        elif op == "receive":
            step["bytes"] = _hex(data)
            firmware.receive(data, now, position)
        elif op == "hardware_fault":
            firmware.latch_hardware_fault(position)
        elif op == "next_frame":
            step["velocity_urad_s"] = velocity
            step["frame"] = _hex(firmware.next_frame(now, position, velocity) or b"")
        step["expect"] = {"mode": int(firmware.mode), "faults": int(firmware.faults),
                          "target_urad": list(firmware.target_urad), "ack_seq": firmware.ack_seq,
                          "ack_valid": firmware.ack_valid,
                          "rx_rejected": firmware.decoder.counters.rejected}
        steps.append(step)
    return {"config": {"lower_urad": list(config.lower_urad), "upper_urad": list(config.upper_urad),
                       "watchdog_us": config.watchdog_us, "status_interval_us": config.status_interval_us,
                       "capabilities": config.capabilities, "firmware": config.firmware},
            "steps": steps}


def build_vectors() -> dict:
    return {
        "about": "r_mini serial protocol v1 test vectors (hardware/PROTOCOL.md). Generated by "
                 "`python tools/vectors.py`; do not edit. Byte strings are hex.",
        "counter_names": [f for f in DecoderCounters.__dataclass_fields__],
        "crc16": _crc_cases(),
        "cobs": _cobs_cases(),
        "fixed_point": _fixed_point_cases(),
        "messages": _message_cases(),
        "rejects": _reject_cases(),
        "sequence": _sequence_case(),
        "arm_scenario": _scenario(),
    }


def render_json(vectors: dict) -> str:
    return json.dumps(vectors, indent=1) + "\n"


# ---- C header -----------------------------------------------------------------------------

def _c_bytes(name: str, hex_text: str) -> str:
    data = bytes.fromhex(hex_text)
    body = ", ".join(f"0x{b:02x}" for b in data) or "0x00"
    return f"static const uint8_t {name}[] = {{{body}}};\n"


def _c_string(text: str) -> str:
    return json.dumps(text)  # ASCII only here; JSON string escapes are valid C escapes


def _c_ints(values) -> str:
    return "{" + ", ".join(_c_int(v) for v in values) + "}"


def _c_int(value: int) -> str:
    return "(-2147483647 - 1)" if value == -2**31 else str(value)


def _c_counters(counters: dict, names) -> str:
    return "{" + ", ".join(f".{n} = {counters[n]}u" for n in names) + "}"


def _c_message(case: dict) -> str:
    kind = case["type"].lower()
    f = case["fields"]
    if kind == "hello":
        body = f".protocol_version = {f['protocol_version']}, .num_joints = {f['num_joints']}"
    elif kind == "info":
        body = (f".protocol_version = {f['protocol_version']}, .num_joints = {f['num_joints']}, "
                f".capabilities = {f['capabilities']}, .watchdog_ms = {f['watchdog_ms']}, "
                f".firmware = {_c_string(f['firmware'])}")
    elif kind == "command":
        body = f".flags = {f['flags']}, .position_urad = {_c_ints(f['position_urad'])}"
    else:
        body = (f".ack_seq = {f['ack_seq']}, .mode = {f['mode']}, .flags = {f['flags']}, "
                f".faults = {f['faults']}, .rx_rejected = {f['rx_rejected']}, "
                f".position_urad = {_c_ints(f['position_urad'])}, "
                f".velocity_urad_s = {_c_ints(f['velocity_urad_s'])}")
    return (f"{{.type = RMINI_MSG_{case['type']}, .seq = {case['seq']}, .time_us = {case['time_us']}u, "
            f".u.{kind} = {{{body}}}}}")


_OPS = {"init": "OP_INIT", "tick": "OP_TICK", "receive": "OP_RECEIVE", "hardware_fault": "OP_HARDWARE_FAULT",
        "next_frame": "OP_NEXT_FRAME"}
_ACCEPT = {"arm": "RMINI_ARM_ACCEPTS", "host": "RMINI_HOST_ACCEPTS"}


def render_c_header(json_text: str) -> str:
    """The C rendering of test_vectors.json for hardware/firmware/test/test_rmini.c."""
    v = json.loads(json_text)
    names = v["counter_names"]
    out = ["/* Generated by `python tools/vectors.py` from hardware/test_vectors.json.\n"
           " * Do not edit: a test fails when this file and the JSON disagree. */\n",
           "#ifndef RMINI_TEST_VECTORS_H\n#define RMINI_TEST_VECTORS_H\n\n",
           "#include <stddef.h>\n#include <stdint.h>\n\n",
           "#include \"rmini_arm.h\"\n#include \"rmini_protocol.h\"\n\n",
           "struct crc_vector { const uint8_t *input; size_t len; uint16_t crc; };\n",
           "struct cobs_vector { const uint8_t *decoded; size_t decoded_len; const uint8_t *encoded; "
           "size_t encoded_len; };\n",
           "struct fixed_point_vector { double value; int32_t micro; };\n",
           "struct message_vector { const char *name; const uint8_t *payload; size_t payload_len; "
           "const uint8_t *frame; size_t frame_len; rmini_message_t message; };\n",
           "struct reject_vector { const char *name; uint8_t accept; const uint8_t *wire; size_t len; "
           "int accepted; rmini_counters_t counters; };\n",
           "struct sequence_step { const uint8_t *wire; size_t len; int accepted; };\n",
           "enum scenario_op { OP_INIT, OP_TICK, OP_RECEIVE, OP_HARDWARE_FAULT, OP_NEXT_FRAME };\n",
           "struct scenario_step { enum scenario_op op; uint32_t now_us; int32_t position_urad[6]; "
           "int32_t velocity_urad_s[6]; const uint8_t *bytes; size_t len; const char *note; uint8_t mode; "
           "uint16_t faults; int32_t target_urad[6]; uint16_t ack_seq; uint8_t ack_valid; "
           "uint32_t rx_rejected; };\n\n"]

    def table(kind, rows):
        lines = "".join(f"    {r},\n" for r in rows)
        out.append(f"static const struct {kind} {kind}s[] = {{\n{lines}}};\n")
        out.append(f"#define N_{kind.upper()}S (sizeof {kind}s / sizeof {kind}s[0])\n\n")

    rows = []
    for i, c in enumerate(v["crc16"]):
        out.append(_c_bytes(f"crc_in_{i}", c["input"]))
        rows.append(f"{{crc_in_{i}, {len(c['input']) // 2}, 0x{c['crc']:04x}}}")
    table("crc_vector", rows)
    rows = []
    for i, c in enumerate(v["cobs"]):
        out.append(_c_bytes(f"cobs_dec_{i}", c["decoded"]) + _c_bytes(f"cobs_enc_{i}", c["encoded"]))
        rows.append(f"{{cobs_dec_{i}, {len(c['decoded']) // 2}, cobs_enc_{i}, {len(c['encoded']) // 2}}}")
    table("cobs_vector", rows)
    table("fixed_point_vector", [f"{{{c['value_hex']}, {_c_int(c['micro'])}}}" for c in v["fixed_point"]])
    rows = []
    for i, c in enumerate(v["messages"]):
        out.append(_c_bytes(f"msg_payload_{i}", c["payload"]) + _c_bytes(f"msg_frame_{i}", c["frame"]))
        rows.append(f"{{{_c_string(c['name'])}, msg_payload_{i}, {len(c['payload']) // 2}, msg_frame_{i}, "
                    f"{len(c['frame']) // 2}, {_c_message(c)}}}")
    table("message_vector", rows)
    rows = []
    for i, c in enumerate(v["rejects"]):
        out.append(_c_bytes(f"reject_wire_{i}", c["wire"]))
        rows.append(f"{{{_c_string(c['name'])}, {_ACCEPT[c['receiver']]}, reject_wire_{i}, "
                    f"{len(c['wire']) // 2}, {c['accepted']}, {_c_counters(c['counters'], names)}}}")
    table("reject_vector", rows)
    rows = []
    for i, s in enumerate(v["sequence"]["steps"]):
        out.append(_c_bytes(f"seq_wire_{i}", s["wire"]))
        rows.append(f"{{seq_wire_{i}, {len(s['wire']) // 2}, {int(s['accepted'])}}}")
    table("sequence_step", rows)
    out.append(f"static const rmini_counters_t sequence_counters = "
               f"{_c_counters(v['sequence']['counters'], names)};\n\n")
    sc = v["arm_scenario"]
    cfg = sc["config"]
    out.append(f"static const rmini_arm_config_t scenario_config = {{"
               f".lower_urad = {_c_ints(cfg['lower_urad'])}, "
               f".upper_urad = {_c_ints(cfg['upper_urad'])}, .watchdog_us = {cfg['watchdog_us']}u, "
               f".status_interval_us = {cfg['status_interval_us']}u, .capabilities = {cfg['capabilities']}, "
               f".firmware = {_c_string(cfg['firmware'])}}};\n")
    rows = []
    for i, s in enumerate(sc["steps"]):
        data = s.get("bytes", s.get("frame", ""))
        out.append(_c_bytes(f"scenario_bytes_{i}", data))
        e = s["expect"]
        rows.append(f"{{{_OPS[s['op']]}, {s['now_us']}u, {_c_ints(s['position_urad'])}, "
                    f"{_c_ints(s.get('velocity_urad_s', [0] * 6))}, scenario_bytes_{i}, {len(data) // 2}, "
                    f"{_c_string(s['note'])}, {e['mode']}, {e['faults']}, {_c_ints(e['target_urad'])}, "
                    f"{e['ack_seq']}, {int(e['ack_valid'])}, {e['rx_rejected']}u}}")
    table("scenario_step", rows)
    out.append("#endif\n")
    return "".join(out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the committed files are out of date")
    args = parser.parse_args(argv)
    json_text = render_json(build_vectors())
    outputs = {VECTORS_JSON: json_text, VECTORS_HEADER: render_c_header(json_text)}
    stale = [p for p, text in outputs.items() if not p.exists() or p.read_text() != text]
    if args.check:
        for path in outputs:
            print(f"{path.relative_to(REPO_ROOT)}: {'OUT OF DATE' if path in stale else 'up to date'}")
        return 1 if stale else 0
    for path, text in outputs.items():
        Path(path).write_text(text)
        print(f"wrote {path.relative_to(REPO_ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
