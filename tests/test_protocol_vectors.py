"""The shared protocol vectors are reproducible from their independent generator."""

import json
import runpy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_vectors_file_matches_generator():
    generator = runpy.run_path(str(ROOT / "protocol" / "make_vectors.py"))
    expected = generator["vectors"]()
    stored = json.loads((ROOT / "protocol" / "vectors.json").read_text())
    assert stored == expected
    assert stored["crc16_ccitt_false"][0] == {"data": b"123456789".hex(), "crc": "29b1"}
    assert stored["crc32"][0]["crc"] == "cbf43926"
