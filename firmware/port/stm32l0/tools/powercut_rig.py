#!/usr/bin/env python3
"""Power-cut rig for the bench (docs/bringup.md, "The power-cut rig").

Repeats: power on, wait for the tool, check its log against everything seen before, set
the clock, start a measurement (MEASURE NOW), cut the power at a random moment of that
measurement (the record is written near its end), wait, and again. After every reboot:

  * every record read before the cut is still there, byte for byte (committed = seen);
  * at most one record more than before (the one in flight), intact, with the next
    sequence number and a time no later than the cut: nothing from the dead;
  * every record passes its CRC, epoch and index checks, and LOG_CRC matches the bytes;
  * the reset cause is power-on.

Power is switched by a modem-control line of a USB-serial adapter driving a MOSFET:

    python3 powercut_rig.py --port /dev/ttyUSB0 --power-port /dev/ttyUSB1 --power-line rts \
        --cycles 500 --csv rig.csv

`--power-port` may be the PC-link adapter itself (its DTR/RTS are free). `--invert` if the
driver switches the supply on when the line is deasserted. `--sim BUILD/boretrace-fw-sim`
runs the same loop against the host simulator (a "cut" on its control channel), which
is how the rig itself is tested. Needs pyserial and the boretrace package.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import random
import subprocess
import sys
import tempfile
import time

import serial

from boretrace.device.client import Client, LinkError
from boretrace.device.framing import crc32
from boretrace.device.messages import Record

POWER_ON = 0x01


class LinePower:
    """The supply switched by DTR or RTS of a serial adapter."""

    def __init__(self, path: str, line: str, invert: bool, pc_port: str) -> None:
        self.port = serial.Serial()
        self.port.port = path
        self.port.dtr = self.port.rts = invert  # off before opening, if the driver allows
        self.port.open()
        self.line, self.invert, self.pc = line, invert, pc_port

    def set(self, on: bool) -> None:
        setattr(self.port, self.line, on != self.invert)

    def on(self) -> str:
        self.set(True)
        return self.pc

    def off(self) -> None:
        self.set(False)


class SimPower:
    """The host simulator: power on = start it on the same state; off = a power cut."""

    def __init__(self, exe: str, state: str) -> None:
        self.exe, self.state, self.proc, self.control = exe, state, None, None

    def on(self) -> str:
        self.proc = subprocess.Popen(
            [self.exe, "--state", self.state], stdout=subprocess.PIPE, text=True
        )
        ports = {}
        while True:
            line = self.proc.stdout.readline().strip()
            if line == "ready" or not line:
                break
            key, value = line.split(" ", 1)
            ports[key] = value
        self.control = open(ports["control"], "w")
        return ports["pc"]

    def off(self) -> None:
        if self.proc is None:
            return
        self.control.write("cut\n")
        self.control.flush()
        self.proc.wait(timeout=10)
        self.control.close()
        self.proc = None


def connect(path: str, boot_timeout: float) -> tuple[Client, float]:
    """Wait for the tool to answer INFO; returns the client and the boot time, s."""
    start = time.monotonic()
    while time.monotonic() - start < boot_timeout:
        try:
            client = Client(path, timeout_s=0.3, retries=0)
        except LinkError:
            time.sleep(0.05)
            continue
        try:
            client.info()
            client.timeout_s, client.retries = 1.0, 4
            return client, time.monotonic() - start
        except LinkError:
            client.close()
    raise LinkError(f"the tool did not answer within {boot_timeout} s of power-on")


def read_all(client: Client) -> list[bytes]:
    info = client.info()
    out: list[bytes] = []
    while len(out) < info.records:
        out += client.read(len(out), min(15, info.records - len(out)))
    count, crc = client.log_crc()
    data = b"".join(out)
    if count != len(out) or crc != crc32(data):
        raise AssertionError(f"LOG_CRC {count}/{crc:08x} does not match the records read")
    for k, raw in enumerate(out):
        rec = Record.parse(raw)  # raises on a bad CRC
        if rec.epoch != info.epoch or rec.seq != k:
            raise AssertionError(f"record {k} is {rec.epoch}/{rec.seq}, epoch {info.epoch}")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--port", help="the PC link (RS232 adapter)")
    ap.add_argument("--power-port", help="adapter whose modem line switches the supply")
    ap.add_argument("--power-line", choices=("dtr", "rts"), default="rts")
    ap.add_argument("--invert", action="store_true", help="supply on when the line is off")
    ap.add_argument("--sim", help="run against this boretrace-fw-sim instead of hardware")
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--off-time", type=float, default=1.0, help="seconds without power")
    ap.add_argument(
        "--window",
        type=float,
        default=3.0,
        help="the cut falls uniformly in [0, window] s after MEASURE NOW",
    )
    ap.add_argument("--boot-timeout", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--csv", help="append one row per cycle")
    args = ap.parse_args()
    if args.sim:
        power = SimPower(args.sim, tempfile.mkdtemp(prefix="bt_rig_"))
    elif args.port and args.power_port:
        power = LinePower(args.power_port, args.power_line, args.invert, args.port)
    else:
        ap.error("give --port and --power-port, or --sim")
    rng = random.Random(args.seed)
    sink = open(args.csv, "a", newline="") if args.csv else None
    rows = csv.writer(sink) if sink else None
    if rows:
        rows.writerow(
            [
                "cycle",
                "cut_after_s",
                "boot_s",
                "before",
                "after",
                "in_flight_kept",
                "reset_cause",
                "verdict",
                "note",
            ]
        )
    known: list[bytes] = []
    failures = 0
    last_cut = None
    delay = 0.0
    for cycle in range(args.cycles + 1):
        path = power.on()
        verdict, note, kept, cause, boot_s = "ok", "", "", "", 0.0
        before, after = len(known), len(known)
        try:
            client, boot_s = connect(path, args.boot_timeout)
            cause = f"0x{client.status().reset_cause:02x}"
            now = read_all(client)
            after = len(now)
            if now[: len(known)] != known:
                raise AssertionError("a record seen before the cut changed or vanished")
            extra = now[len(known) :]
            if len(extra) > 1:
                raise AssertionError(f"{len(extra)} new records after one measurement")
            if extra:
                rec = Record.parse(extra[0])
                if last_cut is not None and rec.time > last_cut + 2:
                    raise AssertionError(f"record time {rec.time} after the cut {last_cut:.0f}")
                kept = "yes"
            elif cycle:
                kept = "no"
            if cycle and client.status().reset_cause != POWER_ON:
                raise AssertionError(f"reset cause {cause}, expected power-on")
            known = now
            info = client.info()
            if info.records >= info.capacity - 1:
                client.erase()
                known = []
                note = "log full: erased"
            client.set_time()  # lost with the power
            cfg = client.get_config()
            if (cfg.warmup_s, cfg.averaging_s) != (1, 1):
                client.set_config(dataclasses.replace(cfg, warmup_s=1, averaging_s=1))
            if cycle < args.cycles:
                client.measure_now()
                delay = rng.uniform(0.0, args.window)
                time.sleep(delay)
            client.close()
        except (AssertionError, LinkError, ValueError) as exc:
            verdict, note = "FAIL", str(exc)
            failures += 1
        last_cut = time.time()
        if rows:
            rows.writerow(
                [
                    cycle,
                    f"{delay:.3f}" if cycle else "",
                    f"{boot_s:.2f}",
                    before,
                    after,
                    kept,
                    cause,
                    verdict,
                    note,
                ]
            )
            sink.flush()
        print(
            f"cycle {cycle}: {verdict} {note} (records {before} -> {after}, in flight kept:"
            f" {kept or '-'}, boot {boot_s:.2f} s)",
            flush=True,
        )
        if cycle < args.cycles:
            power.off()
            time.sleep(args.off_time)
    power.off()
    print(f"{args.cycles} cuts, {failures} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
