"""Mutation check of the record log: each rule of log.c, broken on purpose, must make a test fail.

Copies firmware/ and protocol/ to WORK_DIR (default build/mutate), configures a Debug build
of the copy there, then applies one mutation at a time to the copy's core/src/log.c,
rebuilds the log's tests, runs them and prints which fail; the working tree is never
touched. Usage: python3 firmware/tests/mutate.py [WORK_DIR] [NAME ...]. docs/log-format.md
lists the result. Exit status 1 when some mutation survives.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

# name -> (text in log.c, its broken replacement)
MUTATIONS: dict[str, tuple[str, str]] = {
    "page guard always true": (
        "static bool page_guard(bt_log *log, int copy, uint32_t s)\n{\n",
        "static bool page_guard(bt_log *log, int copy, uint32_t s)\n{\n    return true;\n",
    ),
    "a second home for a block that lost its seq": (
        "log->slot_of[rec->seq] == j && !twin_known(log, rec->seq)",
        "!twin_known(log, rec->seq)",
    ),
    "page skip one short": (
        "uint32_t skip = per_page(log) - s % per_page(log);",
        "uint32_t skip = per_page(log) - s % per_page(log) - 1u;",
    ),
    "page skip one long": (
        "uint32_t skip = per_page(log) - s % per_page(log);",
        "uint32_t skip = per_page(log) - s % per_page(log) + 1u;",
    ),
    "marker copy B over a failed copy A": (
        "(in_slot0 && !other_copy_sound(log, t == ERASE_MARKER_A ? 1 : 0))",
        "(in_slot0 && t == ERASE_MARKER_A && !other_copy_sound(log, 1))",
    ),
    "marker over either copy of slot 0, whatever the other holds": (
        "(in_slot0 && !other_copy_sound(log, t == ERASE_MARKER_A ? 1 : 0))",
        "(in_slot0 && false && !other_copy_sound(log, 0))",
    ),
    "no rescan for a newer epoch": (
        "if (info.max_epoch > log->epoch) {",
        "if (info.max_epoch > log->epoch && false) {",
    ),
    "slot 0's epoch ignored": (
        "uint32_t e0 = slot0_epoch(mem);",
        "uint32_t e0 = 0u * slot0_epoch(mem);",
    ),
    "seq <= slot loosened to seq <= slot + 1": (
        "rec.seq <= slot ? COPY_LIVE",
        "rec.seq <= slot + 1u ? COPY_LIVE",
    ),
    "no duplicate after a single copy": (
        "    log->single++;\n",
        "    log->single++;\n    return BT_LOG_OK;\n",
    ),
    "a copy failing its CRC not read again": (
        "            if (blank) {\n                return;",
        "            if (true) {\n                return;",
    ),
    "the write call trusted over the read-back": (
        "    (void)mem->write(mem->ctx, addr, buf, len);",
        "    if (mem->write(mem->ctx, addr, buf, len) != 0) {\n        return WRITE_WRONG;\n    }",
    ),
    "seq of an append whose copy may be there given again": (
        "if (found == WRITE_UNKNOWN) {",
        "if (found == WRITE_UNKNOWN && false) {",
    ),
    "slots tried not read again after a failed append": (
        "write_result found = find_landed(log, tried, n_tried, raw, &home);",
        "write_result found = n_tried > 99u ? find_landed(log, tried, n_tried, raw, &home)"
        " : WRITE_UNKNOWN;",
    ),
    "next try on the page of a copy that may be there": (
        "if (a == WRITE_UNKNOWN && s + 1u",
        "if (false && a == WRITE_UNKNOWN && s + 1u",
    ),
    "no second home before a page write risks a neighbour's only copy": (
        "} else if (j != s && rec == &c[copy]",
        "} else if (false && j != s && rec == &c[copy]",
    ),
    "erase writes over the last block telling the epoch": (
        "(!done && tells[t] && n_tells == 1)",
        "false",
    ),
    "two blocks of one seq decided by the first slot": (
        "} else if (h == NULL || wins_conflict(log, log->slot_of[k], &a, &b)) {",
        "} else if (h == NULL || (false && wins_conflict(log, log->slot_of[k], &a, &b))) {",
    ),
}

TESTS = [
    ["test_log"],
    ["test_log_runner"],
    ["log_explorer", "--seed", "1", "--trials", "3000"],
]


def run_tests(build: Path) -> list[str]:
    """Rebuild the log's tests; the names of those that fail (or 'build' if it fails)."""
    targets = [t[0] for t in TESTS]
    made = subprocess.run(
        ["cmake", "--build", str(build), "--target", *targets],
        capture_output=True,
        text=True,
    )
    if made.returncode != 0:
        return ["build"]
    failed = []
    for cmd in TESTS:
        done = subprocess.run([str(build / cmd[0]), *cmd[1:]], capture_output=True, text=True)
        if done.returncode != 0:
            failed.append(cmd[0] + first_failure(done.stdout + done.stderr))
        if cmd[0] == "test_log" and failed:
            break  # the cheap test caught it: the rest need not run
    return failed


def first_failure(output: str) -> str:
    """The first failing cmocka test or explorer trial named in `output`, as ' (name)'."""
    for line in output.splitlines():
        if line.startswith("[  FAILED  ] ") and "test(s)" not in line:
            return f" ({line.removeprefix('[  FAILED  ] ').strip()})"
        if "FAILED:" in line:
            return " (" + line.split(" FAILED")[0].removeprefix("log_explorer: ") + ")"
    return ""


def main(argv: list[str]) -> int:
    work = Path(argv[1]) if len(argv) > 1 else REPO / "build" / "mutate"
    chosen = argv[2:] or list(MUTATIONS)
    for part in ("firmware", "protocol"):
        shutil.rmtree(work / part, ignore_errors=True)
        shutil.copytree(REPO / part, work / part)
    build = work / "build"
    subprocess.run(
        [
            "cmake",
            "-S",
            str(work / "firmware"),
            "-B",
            str(build),
            "-DCMAKE_BUILD_TYPE=Debug",
            f"-DPython3_EXECUTABLE={sys.executable}",
        ],
        check=True,
        capture_output=True,
    )
    log_c = work / "firmware" / "core" / "src" / "log.c"
    original = log_c.read_text()
    failing = run_tests(build)
    if failing:
        print(f"the unmutated log already fails: {', '.join(failing)}", flush=True)
        return 1
    survivors = []
    for name in chosen:
        old, new = MUTATIONS[name]
        if original.count(old) != 1:
            print(f"{name}: text not found once in log.c", flush=True)
            survivors.append(name)
            continue
        log_c.write_text(original.replace(old, new))
        failed = run_tests(build)
        print(f"{name}: {'caught by ' + ', '.join(failed) if failed else 'SURVIVES'}", flush=True)
        if not failed or failed == ["build"]:
            survivors.append(name)
    log_c.write_text(original)
    return 1 if survivors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
