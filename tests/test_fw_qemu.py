"""The firmware image for an emulated Cortex-M0 (QEMU's `microbit`, nRF51822) driven by the
product's device client over the emulated UART's pseudo-terminal: the unchanged core on
the instruction set of the real board, with its record memory in a host file
(semihosting), so that killing QEMU is a power cut and restarting it a power-up."""

from __future__ import annotations

import os
import re
import select
import shutil
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from boretrace.device.client import Client
from boretrace.device.messages import Config, Record, Reply

ROOT = Path(__file__).resolve().parents[1]
IMAGE = ROOT / "build" / "qemu" / "boretrace-fw-qemu.elf"
MEM_FILE = "mem.bin"  # records (64 KiB) then settings (1 KiB), in QEMU's working directory
MEM_BYTES = 65536 + 1024
T0 = 1_800_000_000
WARMUP_S = 1
AVERAGING_S = 1
INTERVAL_S = WARMUP_S + AVERAGING_S + 5  # the shortest interval the firmware accepts
COUNT = 2
REPLY_TIMEOUT_S = 1.0  # the client's default
BOOT_TIMEOUT_S = 5.0
QEMU_OPTIONS = "-machine microbit -display none -monitor none -serial pty".split()
PTY_LINE = re.compile(rb"char device redirected to (/dev/pts/\d+) \(label serial0\)")


class Qemu:
    """One power-up of the emulated board: QEMU with its UART on a pseudo-terminal."""

    def __init__(self, workdir: Path) -> None:
        qemu = shutil.which("qemu-system-arm")
        if qemu is None:
            pytest.fail("qemu-system-arm is not installed (`make system-deps` installs it)")
        # QEMU prints the pty's name on stdout, which it buffers unless it is a terminal
        self._out, slave = os.openpty()
        semihosting = f"enable=on,target=native,arg=boretrace,arg={MEM_FILE}"
        self.proc = subprocess.Popen(
            [qemu, *QEMU_OPTIONS, "-kernel", str(IMAGE), "-semihosting-config", semihosting],
            cwd=workdir,
            stdin=subprocess.DEVNULL,
            stdout=slave,
            stderr=slave,
        )
        os.close(slave)
        self.pty = self._await_pty(deadline=time.monotonic() + 10.0)

    def _await_pty(self, deadline: float) -> str:
        seen = b""
        while time.monotonic() < deadline and self.proc.poll() is None:
            ready, _, _ = select.select([self._out], [], [], 0.1)
            if ready:
                seen += os.read(self._out, 1024)
                match = PTY_LINE.search(seen)
                if match:
                    return match.group(1).decode()
        self.close()
        pytest.fail(f"QEMU did not report its serial pty: {seen.decode(errors='replace')!r}")

    def close(self) -> None:
        """Power cut: QEMU is killed at once, like pulling the battery."""
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=5)
        if self._out >= 0:
            os.close(self._out)
            self._out = -1


class Links:
    """The clients of every power-up, for the round-trip and retry totals (the client
    counts them) and the commands that needed retries (its transact, wrapped)."""

    def __init__(self) -> None:
        self.clients: list[Client] = []
        self.retried_cmds: list[int] = []

    def connect(self, board: Qemu) -> Client:
        client = Client(board.pty, timeout_s=REPLY_TIMEOUT_S)
        transact = client.transact

        def counted(cmd: int, args: bytes = b"", check: bool = True) -> Reply:
            before = client.retried
            try:
                return transact(cmd, args, check)
            finally:
                self.retried_cmds += [cmd] * (client.retried - before)

        client.transact = counted  # type: ignore[method-assign]
        self.clients.append(client)
        # the first request waits out the boot (QEMU starting, the log mount), which a
        # loaded host can stretch past the client's 1 s timeout; then the normal timeout
        client.timeout_s = BOOT_TIMEOUT_S
        client.info()
        client.timeout_s = REPLY_TIMEOUT_S
        return client

    @property
    def round_trips(self) -> int:
        return sum(c.round_trips for c in self.clients)

    @property
    def retries(self) -> int:
        return sum(c.retried for c in self.clients)


@pytest.fixture
def boot(tmp_path: Path) -> Iterator[Callable[[], Qemu]]:
    """Starts the board (again) on the same memory file; every QEMU is killed at the end."""
    if not IMAGE.exists():
        pytest.fail(f"{IMAGE.relative_to(ROOT)} is missing: run `make firmware-qemu` first")
    boards: list[Qemu] = []

    def start() -> Qemu:
        boards.append(Qemu(tmp_path))
        return boards[-1]

    try:
        yield start
    finally:
        for board in boards:
            board.close()


@pytest.fixture
def links() -> Iterator[Links]:
    made = Links()
    try:
        yield made
    finally:
        for client in made.clients:
            client.close()


def wait_state(client: Client, state: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if client.status().state == state:
            return
        time.sleep(0.25)
    pytest.fail(f"the tool did not reach state {state!r} within {timeout_s} s")


def check_record(rec: Record, epoch: int, seq: int, surface: bool) -> None:
    assert (rec.epoch, rec.seq) == (epoch, seq)
    assert rec.has_angles and rec.status & 0x0F == 0x0F  # angles, raw, PT100, clock set
    assert bool(rec.status & 0x10) == surface
    assert (rec.faults, rec.attempts, rec.duration_s) == (0, 1, AVERAGING_S)
    # what the port's stub module answers
    assert (rec.inc_deg, rec.azi_deg, rec.tf_deg) == (12.3456, 234.5678, -45.6789)
    assert rec.raw == (0.25, 100.25, 200.25, 300.25, 400.25, 500.25)
    assert rec.module_temp_c is not None and 40.0 <= rec.module_temp_c < 41.0
    # the host port's MAX31865 model with its PT100 at 100 ohm
    assert rec.borehole_temp_c is not None and abs(rec.borehole_temp_c) < 0.1


def test_qemu_schedule_download_power_cycle_erase(
    boot: Callable[[], Qemu], links: Links, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    started = time.monotonic()
    board = boot()
    client = links.connect(board)

    info = client.info()
    assert (info.protocol, info.records, info.clock_set) == (1, 0, False)
    assert info.capacity > COUNT + 1
    assert (tmp_path / MEM_FILE).stat().st_size == MEM_BYTES
    epoch = info.epoch

    client.set_time(T0)
    clock, valid = client.get_time()
    assert valid and T0 <= clock <= T0 + 1
    first = T0 + 3
    cfg = Config("continuous", first, INTERVAL_S, COUNT, warmup_s=WARMUP_S, averaging_s=AVERAGING_S)
    assert cfg.problem(clock) == 0
    client.set_config(cfg)
    assert client.get_config() == cfg
    assert client.arm() == first
    # the second measurement ends at first + interval + averaging: ~10 s of real time
    wait_state(client, "done", timeout_s=INTERVAL_S * COUNT + 10)
    client.disarm()
    client.measure_now()
    wait_state(client, "idle", timeout_s=WARMUP_S + AVERAGING_S + 10)

    records = client.download(tmp_path / "download.bin")  # checked against LOG_CRC
    assert len(records) == COUNT + 1
    for k, rec in enumerate(records[:COUNT]):
        check_record(rec, epoch, k, surface=False)
        due = first + k * INTERVAL_S
        assert due + AVERAGING_S <= rec.time <= due + AVERAGING_S + 2
    check_record(records[COUNT], epoch, COUNT, surface=True)
    status = client.status()
    assert (status.faults, status.reset_cause) == ([], 0x01)  # power-on
    raw = (tmp_path / "download.bin").read_bytes()

    # power cut and power-up: the records survive in the memory file, the clock does not
    board.close()
    board = boot()
    client = links.connect(board)
    info = client.info()
    assert (info.records, info.epoch, info.clock_set) == (COUNT + 1, epoch, False)
    again = client.download(tmp_path / "again.bin")
    assert (tmp_path / "again.bin").read_bytes() == raw and len(again) == COUNT + 1

    new_epoch = client.erase()
    assert new_epoch != epoch
    info = client.info()
    assert (info.records, info.epoch) == (0, new_epoch)
    assert client.log_crc()[0] == 0

    # the erase is durable too
    board.close()
    client = links.connect(boot())
    info = client.info()
    assert (info.records, info.epoch) == (0, new_epoch)

    wall = time.monotonic() - started
    with capsys.disabled():
        print(
            f"\nqemu microbit: {links.round_trips} round trips, {links.retries} retries, "
            f"{wall:.1f} s" + (f" (retried commands {links.retried_cmds})" if links.retries else "")
        )
    assert wall < 60
