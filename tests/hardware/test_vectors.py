"""The shared vectors: committed files are what the generator writes, and Python meets every one."""

import json
import sys

import pytest
from helpers import REPO

from rmini_drake.hardware import cobs
from rmini_drake.hardware.arm_firmware import ArmConfig, ArmFirmware
from rmini_drake.hardware.crc import crc16_ccitt_false
from rmini_drake.hardware.protocol import (
    ARM_ACCEPTS,
    HOST_ACCEPTS,
    MESSAGE_CLASSES,
    MsgType,
    StreamDecoder,
    decode_payload,
    encode_frame,
    encode_payload,
    from_micro,
    to_micro,
)

sys.path.insert(0, str(REPO / "tools"))  # the generator is a tool of the checkout, not of the package
from vectors import (  # noqa: E402
    VECTORS_HEADER,
    VECTORS_JSON,
    build_vectors,
    render_c_header,
    render_json,
)

RECEIVERS = {"arm": ARM_ACCEPTS, "host": HOST_ACCEPTS}


@pytest.fixture(scope="module")
def vectors():
    return json.loads(VECTORS_JSON.read_text())


def test_committed_vectors_are_what_the_generator_writes():
    text = render_json(build_vectors())
    assert VECTORS_JSON.read_text() == text, "run `python tools/vectors.py`"
    assert VECTORS_HEADER.read_text() == render_c_header(text), "run `python tools/vectors.py`"


def test_crc_vectors(vectors):
    for case in vectors["crc16"]:
        assert crc16_ccitt_false(bytes.fromhex(case["input"])) == case["crc"]


def test_cobs_vectors(vectors):
    for case in vectors["cobs"]:
        assert cobs.encode(bytes.fromhex(case["decoded"])).hex() == case["encoded"]
        assert cobs.decode(bytes.fromhex(case["encoded"])).hex() == case["decoded"]


def test_fixed_point_vectors(vectors):
    for case in vectors["fixed_point"]:
        assert float.fromhex(case["value_hex"]) == case["value"]
        assert to_micro(case["value"]) == case["micro"]
        assert from_micro(case["micro"]) == case["micro"] / 1e6


def _message(case):
    cls = MESSAGE_CLASSES[MsgType[case["type"]]]
    fields = {k: tuple(v) if isinstance(v, list) else v for k, v in case["fields"].items()}
    return cls(seq=case["seq"], time_us=case["time_us"], **fields)


def test_message_vectors_byte_for_byte(vectors):
    for case in vectors["messages"]:
        message = _message(case)
        assert encode_payload(message).hex() == case["payload"], case["name"]
        assert encode_frame(message).hex() == case["frame"], case["name"]
        assert decode_payload(bytes.fromhex(case["payload"])) == message, case["name"]


def test_reject_vectors_land_in_their_counters(vectors):
    for case in vectors["rejects"]:
        decoder = StreamDecoder(RECEIVERS[case["receiver"]])
        accepted = decoder.feed(bytes.fromhex(case["wire"]))
        counters = decoder.counters.as_dict()
        del counters["rejected"]
        assert (len(accepted), counters) == (case["accepted"], case["counters"]), case["name"]


def test_sequence_vector(vectors):
    decoder = StreamDecoder(ARM_ACCEPTS)
    for step in vectors["sequence"]["steps"]:
        assert bool(decoder.feed(bytes.fromhex(step["wire"]))) == step["accepted"]
    counters = decoder.counters.as_dict()
    del counters["rejected"]
    assert counters == vectors["sequence"]["counters"]


def test_arm_scenario_replays_through_the_python_state_machine(vectors):
    scenario = vectors["arm_scenario"]
    config = ArmConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in scenario["config"].items()})
    arm = None
    for i, step in enumerate(scenario["steps"]):
        now, position = step["now_us"], step["position_urad"]
        if step["op"] == "init":
            arm = ArmFirmware(config, now, position)
        elif step["op"] == "tick":
            arm.tick(now, position)
        elif step["op"] == "receive":
            arm.receive(bytes.fromhex(step["bytes"]), now, position)
        elif step["op"] == "hardware_fault":
            arm.latch_hardware_fault(position)
        else:
            assert (arm.next_frame(now, position, step["velocity_urad_s"]) or b"").hex() == step["frame"], i
        state = {"mode": int(arm.mode), "faults": arm.faults, "target_urad": list(arm.target_urad),
                 "ack_seq": arm.ack_seq, "ack_valid": arm.ack_valid,
                 "rx_rejected": arm.decoder.counters.rejected}
        assert state == step["expect"], f"step {i}: {step['note']}"


def test_the_scenario_covers_the_watchdog_edge_and_every_fault(vectors):
    """The vectors would be weak if the scenario never reached these states; check it does."""
    steps = vectors["arm_scenario"]["steps"]
    by_note = {s["note"]: s["expect"] for s in steps}
    assert by_note["1 µs before the watchdog"]["mode"] == 2
    assert by_note["watchdog: FAULT, target = current position"] == {
        **by_note["watchdog: FAULT, target = current position"], "mode": 3, "faults": 1}
    assert by_note["COMMAND outside the joint limits: LIMIT"]["faults"] == 2
    assert by_note["board latches HARDWARE"]["faults"] == 4
    assert by_note["corrupted COMMAND: dropped, counted"]["rx_rejected"] == 1
    assert steps[0]["now_us"] > steps[-1]["now_us"]  # the µs clock wrapped
