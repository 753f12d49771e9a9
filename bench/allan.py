"""Benchmark: overlapping Allan deviation of 1e7 rate samples, boretrace against allantools.

Times ``allan.overlapping_adev`` and ``allantools.oadev`` (frequency data) at the same
octave τ set, prints each time, the speed ratio (target ≥ 1: at least as fast) and the
largest relative difference of the deviations (target ≤ 1e-12). Run by hand
(``python bench/allan.py``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from boretrace import allan


def main() -> None:
    """Run the comparison once and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--samples", type=int, default=10_000_000)
    parser.add_argument("--per-octave", type=int, default=1)
    args = parser.parse_args()
    import allantools

    rate = 100.0
    y = np.random.default_rng(1).normal(size=args.samples) * 0.3 + 15.0
    m = allan.averaging_factors(y.size, args.per_octave)
    start = time.perf_counter()
    ours = allan.overlapping_adev(y, m)
    t_ours = time.perf_counter() - start
    start = time.perf_counter()
    _, ref, _, _ = allantools.oadev(y, rate=rate, data_type="freq", taus=m / rate)
    t_ref = time.perf_counter() - start
    print(f"{y.size} samples, {m.size} averaging times")
    print(f"boretrace  {t_ours:8.3f} s")
    print(f"allantools {t_ref:8.3f} s")
    print(f"ratio (allantools / boretrace) {t_ref / t_ours:.2f}x")
    print(f"max relative difference {np.max(np.abs(ours / ref - 1)):.3e}")


if __name__ == "__main__":
    main()
