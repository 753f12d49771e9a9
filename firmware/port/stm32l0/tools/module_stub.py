#!/usr/bin/env python3
"""A stand-in measurement module for bench bring-up (docs/bringup.md): answers the
controller's MODULE_MEASURE requests on a serial port with fixed, recognisable angles.

    python3 module_stub.py --port /dev/ttyACM0 [--wait 1.0] [--silent-every N]

It replies `--wait` seconds after each request (the real module answers when its average
is complete; a short wait keeps bench sessions fast). `--silent-every N` ignores every
N-th request, so the controller's retries and the MODULE_TIMEOUT record can be seen.
Needs pyserial and the boretrace package (framing only).
"""

from __future__ import annotations

import argparse
import struct
import sys
import time

import serial

from boretrace.device.framing import FrameError, FrameReader, decode_frame, encode_frame

MODULE_MEASURE = 0x41
# inclination 12.3456 deg, azimuth 234.5678 deg, toolface 45.6789 deg, module 31.25 degC
ANGLES_E4 = (123456, 2345678, 456789)
MODULE_TEMP_C100 = 3125
RAW = (1.5, -2.25, 9.80665, 0.001, -0.002, 0.003)


def reply(seq: int, averaging_s: int) -> bytes:
    data = struct.pack("<iiih6fH", *ANGLES_E4, MODULE_TEMP_C100, *RAW, averaging_s)
    return encode_frame(bytes([1, seq, MODULE_MEASURE | 0x80, 0]) + data)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--port", required=True, help="serial port of the controller's module link")
    ap.add_argument("--baud", type=int, default=115200)
    ap.add_argument("--wait", type=float, default=1.0, help="seconds before each reply")
    ap.add_argument("--silent-every", type=int, default=0, help="ignore every N-th request")
    args = ap.parse_args()
    port = serial.Serial(args.port, args.baud, timeout=0.02)
    reader = FrameReader()
    pending: list[tuple[float, bytes]] = []
    requests = 0
    while True:
        for wire in reader.feed(port.read(max(1, port.in_waiting))):
            if wire is None:
                continue
            try:
                payload = decode_frame(wire)
            except FrameError as exc:
                print(f"damaged frame: {exc}", flush=True)
                continue
            if len(payload) < 5 or payload[0] != 1 or payload[2] != MODULE_MEASURE:
                print(f"ignored: {payload.hex()}", flush=True)
                continue
            requests += 1
            seq, averaging = payload[1], int.from_bytes(payload[3:5], "little")
            if args.silent_every and requests % args.silent_every == 0:
                print(f"request {requests} (seq {seq}): left unanswered", flush=True)
                continue
            print(f"request {requests} (seq {seq}, averaging {averaging} s)", flush=True)
            pending.append((time.monotonic() + args.wait, reply(seq, averaging)))
        now = time.monotonic()
        for due, wire in [p for p in pending if p[0] <= now]:
            port.write(wire)
            pending.remove((due, wire))


if __name__ == "__main__":
    sys.exit(main())
