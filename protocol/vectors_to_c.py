"""Turn protocol/vectors.json into a C header for the firmware tests (run by CMake)."""

from __future__ import annotations

import json
import sys


def c_bytes(hex_text: str) -> str:
    data = bytes.fromhex(hex_text)
    return "{" + ", ".join(f"0x{b:02x}" for b in data) + ("" if data else "0") + "}"


def main(src: str, dst: str) -> None:
    with open(src, encoding="utf-8") as handle:
        v = json.load(handle)
    out = [
        "/* Generated from protocol/vectors.json by protocol/vectors_to_c.py. */",
        "#include <stddef.h>",
        "#include <stdint.h>",
        "typedef struct { const uint8_t *a; size_t a_len; const uint8_t *b; size_t b_len;"
        " uint32_t value; const char *tag; } bt_vector;",
    ]

    def table(name: str, rows: list[tuple[str, str, int, str]]) -> None:
        for k, (a, b, _, _) in enumerate(rows):
            out.append(f"static const uint8_t {name}_a{k}[] = {c_bytes(a)};")
            out.append(f"static const uint8_t {name}_b{k}[] = {c_bytes(b)};")
        out.append(f"static const bt_vector {name}[] = {{")
        for k, (a, b, value, tag) in enumerate(rows):
            out.append(
                f"  {{{name}_a{k}, {len(a) // 2}, {name}_b{k}, {len(b) // 2}, "
                f'0x{value:x}u, "{tag}"}},'
            )
        out.append("};")
        out.append(f"#define {name.upper()}_COUNT {len(rows)}")

    table("crc16_vectors", [(r["data"], "", int(r["crc"], 16), "") for r in v["crc16_ccitt_false"]])
    table("crc32_vectors", [(r["data"], "", int(r["crc"], 16), "") for r in v["crc32"]])
    table("cobs_vectors", [(r["raw"], r["encoded"], 0, "") for r in v["cobs"]])
    table("frame_vectors", [(r["payload"], r["wire"], 0, "") for r in v["frames"]])
    table("bad_frame_vectors", [(r["wire"], "", 0, r["error"]) for r in v["bad_frames"]])
    table("exchange_vectors", [(r["request"], r["reply"], 0, r["name"]) for r in v["exchanges"]])
    with open(dst, "w", encoding="utf-8") as handle:
        handle.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
