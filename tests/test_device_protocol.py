"""The Python side of the wire protocol against the shared byte-exact vectors."""

import json
import re
from pathlib import Path

import pytest

from boretrace.device.framing import (
    FrameError,
    FrameReader,
    cobs_decode,
    cobs_encode,
    crc16,
    crc32,
    decode_frame,
    encode_frame,
)
from boretrace.device.messages import FAULTS, STATE_REASON, Reply

VECTORS = json.loads(
    (Path(__file__).resolve().parents[1] / "protocol" / "vectors.json").read_text()
)


def test_crcs_match_vectors():
    for case in VECTORS["crc16_ccitt_false"]:
        assert crc16(bytes.fromhex(case["data"])) == int(case["crc"], 16)
    for case in VECTORS["crc32"]:
        assert crc32(bytes.fromhex(case["data"])) == int(case["crc"], 16)


def test_cobs_matches_vectors():
    for case in VECTORS["cobs"]:
        raw, enc = bytes.fromhex(case["raw"]), bytes.fromhex(case["encoded"])
        assert cobs_encode(raw) == enc
        assert cobs_decode(enc) == raw


def test_frames_match_vectors():
    for case in VECTORS["frames"]:
        payload, wire = bytes.fromhex(case["payload"]), bytes.fromhex(case["wire"])
        assert encode_frame(payload) == wire
        assert decode_frame(wire[:-1]) == payload


@pytest.mark.parametrize("case", VECTORS["bad_frames"], ids=lambda c: c["why"])
def test_bad_frames_are_refused_with_the_right_reason(case):
    with pytest.raises(FrameError) as err:
        decode_frame(bytes.fromhex(case["wire"]))
    assert err.value.kind == case["error"]


def test_exchange_requests_are_well_formed_frames():
    for case in VECTORS["exchanges"]:
        if case["reply"] == encode_frame(bytes([1, 0, 0xFF, 1])).hex():
            with pytest.raises(FrameError):  # a garbled request and its NAK
                decode_frame(bytes.fromhex(case["request"])[:-1])
            continue
        request = decode_frame(bytes.fromhex(case["request"])[:-1])
        reply = decode_frame(bytes.fromhex(case["reply"])[:-1])
        assert request[0] == reply[0] == 1
        assert reply[1] == request[1] and reply[2] == request[2] | 0x80


def test_reader_splits_resynchronises_and_bounds():
    wire = encode_frame(b"\x01\x02\x03")
    reader = FrameReader(limit=50)
    assert reader.feed(b"\x00" + wire[:3]) == []
    assert reader.feed(wire[3:] + b"\x55" * 80 + b"\x00" + wire) == [wire[:-1], None, wire[:-1]]


FIRMWARE = Path(__file__).resolve().parents[1] / "firmware" / "core" / "include" / "bt"


def test_every_firmware_reason_and_fault_has_words_on_the_pc():
    """The PC explains each E_STATE reason and fault flag the firmware's headers define."""
    reasons = re.findall(r"BT_WHY_\w+ = (\d+)", (FIRMWARE / "protocol.h").read_text())
    faults = re.findall(
        r"#define BT_FAULT_\w+ (0x[0-9A-Fa-f]+)u", (FIRMWARE / "device.h").read_text()
    )
    assert len(reasons) >= 9 and len(faults) >= 15
    assert sorted(int(r) for r in reasons) == sorted(STATE_REASON)
    assert sorted(int(f, 16) for f in faults) == sorted(FAULTS)


def test_a_time_the_clock_cannot_hold_is_explained():
    """SET_TIME refused with E_STATE 8 reads as the calendar's range, not a generic error."""
    case = next(c for c in VECTORS["exchanges"] if c["name"] == "SET_TIME before 2000")
    reply = Reply.parse(decode_frame(bytes.fromhex(case["reply"])[:-1]))
    assert (reply.status, reply.data) == (6, b"\x08")
    assert reply.explain() == (
        "not possible now: the tool's clock cannot hold that time (its calendar runs 2000-2099)"
    )
