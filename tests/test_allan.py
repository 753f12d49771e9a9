"""Allan deviation and noise terms against constructed truth, allantools, and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from boretrace import allan
from boretrace.cli import main


def white(n: int, tau0: float, density: float, seed: int) -> np.ndarray:
    """White rate noise of density ``density`` (rate·√s): N = density."""
    return np.random.default_rng(seed).normal(size=n) * density / np.sqrt(tau0)


def test_white_noise_recovers_arw_and_slope():
    tau0, density = 0.1, 0.3
    r = allan.analyse(white(200_000, tau0, density, 1), tau0)
    fit = r.fit
    assert abs(fit.arw - density) < 3 * fit.sigma_arw
    assert fit.sigma_arw < 0.02 * density
    slope = np.polyfit(np.log(r.tau[:10]), np.log(r.adev[:10]), 1)[0]
    assert slope == pytest.approx(-0.5, abs=0.02)
    inside = (r.lower <= density / np.sqrt(r.tau)) & (density / np.sqrt(r.tau) <= r.upper)
    assert inside.mean() >= 0.6  # 68.3 % intervals


def test_rate_random_walk_recovers_k():
    tau0, k, density = 1.0, 0.01, 1.0
    rng = np.random.default_rng(2)
    y = white(200_000, tau0, density, 3) + np.cumsum(rng.normal(size=200_000)) * k * np.sqrt(tau0)
    fit = allan.analyse(y, tau0).fit
    assert abs(fit.rrw - k) < 3 * fit.sigma_rrw
    assert abs(fit.arw - density) < 3 * fit.sigma_arw


def gauss_markov_avar(tau, sigma, tc):
    """Allan variance of a first-order Gauss–Markov rate (IEEE Std 952 C.1)."""
    x = tau / tc
    return 2 * sigma**2 * tc / tau * (1 - (3 - 4 * np.exp(-x) + np.exp(-2 * x)) / (2 * x))


def test_gauss_markov_bias_instability_level():
    """White noise plus a Gauss–Markov bias: the curve has a shoulder near the GM peak; the
    instability level is the true curve where its log-log slope is flattest."""
    tau0, n, sigma, tc, density = 1.0, 100_000, 0.05, 200.0, 0.6
    from scipy.signal import lfilter

    phi = np.exp(-tau0 / tc)
    drive = np.random.default_rng(4).normal(size=n) * sigma * np.sqrt(1 - phi**2)
    bias = lfilter([1.0], [1.0, -phi], drive)
    r = allan.analyse(bias + white(n, tau0, density, 5), tau0, per_octave=4)
    truth = np.sqrt(density**2 / r.tau + gauss_markov_avar(r.tau, sigma, tc))
    inside = (r.lower <= truth) & (truth <= r.upper)
    assert inside.mean() >= 0.6
    slope = np.gradient(np.log(truth), np.log(r.tau))
    flat = int(np.argmax(slope))
    assert r.fit.model(r.tau[flat]) == pytest.approx(truth[flat], rel=0.15)
    level = truth[flat] / allan.BIAS_FACTOR
    assert 0.4 * level < r.fit.bias_instability < level  # the flat term carries part of it
    assert r.fit.bias_instability > 3 * r.fit.sigma_bias_instability


def test_edf_white_fm_m1_is_two_thirds_of_n():
    assert allan.oadev_edf(30001, [1], 0)[0] == pytest.approx(2 * 30001 / 3, rel=1e-3)


@pytest.mark.parametrize("per_octave", [1, 3])
def test_agrees_with_allantools(per_octave):
    allantools = pytest.importorskip("allantools", reason="allantools (the peer) not installed")
    y = np.random.default_rng(6).normal(size=20_000) + 3.0
    m = allan.averaging_factors(y.size, per_octave)
    taus, ref, _, _ = allantools.oadev(y, rate=10.0, data_type="freq", taus=m / 10.0)
    assert np.allclose(taus, m / 10.0)
    np.testing.assert_allclose(allan.overlapping_adev(y, m), ref, rtol=1e-12, atol=0)


def test_averaging_factors():
    assert allan.averaging_factors(100).tolist() == [1, 2, 4, 8, 16, 32]
    assert allan.averaging_factors(100, 2).tolist() == [1, 2, 3, 4, 6, 8, 11, 16, 23, 32, 45]


def write_log(path, rows, header="time_s,g1"):
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    return path


def test_cli_writes_csv_json_png(tmp_path):
    y = white(4000, 0.01, 0.6, 7) + 15.0
    rows = [f"{k * 0.01:.2f},{float(v)!r},{-float(v)!r}" for k, v in enumerate(y)]
    log = write_log(tmp_path / "log.csv", rows, "time_s,g1,g2")
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["allan", str(log), "--column", "g1", "-o", str(out)])
    assert result.exit_code == 0, result.output
    header = (out / "allan_g1.csv").read_text().splitlines()[0]
    assert header == "tau_s,adev,lower,upper,edf"
    assert (out / "allan_g1.png").read_bytes()[:4] == b"\x89PNG"
    assert not (out / "allan_g2.csv").exists()
    doc = json.loads((out / "noise_terms.json").read_text())
    arw = doc["channels"]["g1"]["angle_random_walk"]
    assert arw["unit"] == "deg/√h"
    assert abs(arw["value"] - 0.01) < 3 * arw["sigma"]
    assert doc["sample_interval_s"] == pytest.approx(0.01, rel=1e-9)


@pytest.mark.parametrize(
    ("header", "rows", "args", "where"),
    [
        ("time_s", [f"{k}" for k in range(40)], [], ":1: no rate column"),
        ("time_s,g1", [f"{k},1" for k in range(40)], ["--column", "g9"], ":1: field 'g9'"),
        ("time_s,g1", [f"{k},1" for k in range(5)], [], ":1: 5 samples"),
        ("time_s,g1", [f"{k},{'nan' if k == 7 else 1}" for k in range(40)], [], ":9: field 'g1'"),
        ("time_s,g1", [f"{k},{'x' if k == 3 else 1}" for k in range(40)], [], ":5: field 'g1'"),
        ("time_s,g1", [f"{k + (k > 20)},1" for k in range(40)], [], ":23: field 'time_s'"),
        ("g1", ["1"] * 40, [], ":1: field 'time_s'"),
    ],
)
def test_bad_input_exits_2_naming_the_place(tmp_path, header, rows, args, where):
    log = write_log(tmp_path / "bad.csv", rows, header)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["allan", str(log), *args, "-o", str(out)])
    assert result.exit_code == 2, result.output
    line = result.output.strip()
    assert "\n" not in line and f"bad.csv{where}" in line
    assert not out.exists()
