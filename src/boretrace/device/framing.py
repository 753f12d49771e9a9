"""Wire framing (docs/protocol.md): COBS(payload ‖ CRC-16/CCITT-FALSE big-endian) ‖ 0x00."""

from __future__ import annotations

import binascii

MAX_PAYLOAD = 1000


class FrameError(ValueError):
    """A frame that is not valid COBS, too short for its CRC, fails its CRC, or is too long."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind  # "cobs", "short", "crc" or "long"


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor)."""
    return binascii.crc_hqx(data, 0xFFFF)


def crc32(data: bytes, crc: int = 0) -> int:
    """CRC-32/ISO-HDLC, chainable as zlib's."""
    return binascii.crc32(data, crc)


def cobs_encode(data: bytes) -> bytes:
    """Consistent Overhead Byte Stuffing: the result holds no 0x00."""
    out = bytearray([0])
    code_at, code = 0, 1
    for k, byte in enumerate(data):
        if byte == 0:
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
            continue
        out.append(byte)
        code += 1
        if code == 0xFF and k + 1 < len(data):
            out[code_at] = code
            code_at, code = len(out), 1
            out.append(0)
    out[code_at] = code
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    """Inverse of :func:`cobs_encode`; raises FrameError("cobs") on a malformed block."""
    out = bytearray()
    k = 0
    while k < len(data):
        code = data[k]
        k += 1
        if code == 0 or k + code - 1 > len(data):
            raise FrameError("cobs", "malformed COBS block")
        block = data[k : k + code - 1]
        if 0 in block:
            raise FrameError("cobs", "zero byte inside a COBS block")
        out += block
        k += code - 1
        if code != 0xFF and k < len(data):
            out.append(0)
    return bytes(out)


def encode_frame(payload: bytes) -> bytes:
    """Wire bytes of one frame, delimiter included."""
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload of {len(payload)} bytes exceeds {MAX_PAYLOAD}")
    return cobs_encode(payload + crc16(payload).to_bytes(2, "big")) + b"\x00"


def decode_frame(wire: bytes) -> bytes:
    """Payload of one frame's bytes (without the delimiter); raises FrameError."""
    body = cobs_decode(wire)
    if len(body) < 2:
        raise FrameError("short", "frame shorter than its CRC")
    payload, crc = body[:-2], int.from_bytes(body[-2:], "big")
    if len(payload) > MAX_PAYLOAD:
        raise FrameError("long", f"payload of {len(payload)} bytes exceeds {MAX_PAYLOAD}")
    if crc16(payload) != crc:
        raise FrameError("crc", "CRC mismatch")
    return payload


class FrameReader:
    """Splits a byte stream into frames at 0x00 delimiters, with a bounded buffer."""

    def __init__(self, limit: int = 2 * MAX_PAYLOAD) -> None:
        self._buf = bytearray()
        self._limit = limit
        self._overflow = False

    def feed(self, data: bytes) -> list[bytes | None]:
        """Frames completed by ``data``: their bytes, or None for an overlong one."""
        frames: list[bytes | None] = []
        for byte in data:
            if byte == 0:
                if self._overflow:
                    frames.append(None)
                elif self._buf:
                    frames.append(bytes(self._buf))
                self._buf.clear()
                self._overflow = False
            elif len(self._buf) < self._limit:
                self._buf.append(byte)
            else:
                self._overflow = True
        return frames
