"""``cal.json``: the calibration file (versioned, units stated) and its reader.

The coefficient block is shared with the virtual probe's ``truth.json`` so that a
truth file can be compared key by key with a calibration.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError
from .sensors import SensorModel

FORMAT = "boretrace-calibration"
VERSION = 1

UNITS = {
    "accelerometer.bias": "pulses/s",
    "accelerometer.scale": "pulses/s per m/s^2; row j = [KX_j, KY_j, KZ_j]",
    "gyro.scale": "pulses per arcsecond; row i = [KX_i, KY_i, KZ_i]",
    "gyro.bias_deg_h": "deg/h",
    "gyro.g_sensitivity_deg_h_per_g": "deg/h per g (g = 9.80665 m/s^2)",
    "noise.gyro_density_deg_h_rts": (
        "(deg/h)*sqrt(s): the 1-sigma noise of a T-second mean rate is this / sqrt(T)"
    ),
    "noise.accel_density_ms2_rts": "(m/s^2)*sqrt(s)",
    "site.latitude_deg": "deg",
    "site.height_m": "m",
    "site.gravity_ms2": "m/s^2",
}


def model_to_dict(model: SensorModel) -> dict[str, dict[str, Any]]:
    """The coefficient block in cal.json units."""
    return {
        "accelerometer": {
            "bias": model.accel_bias.tolist(),
            "scale": model.accel_scale.tolist(),
        },
        "gyro": {
            "scale": model.gyro_scale.tolist(),
            "bias_deg_h": model.gyro_bias_deg_h.tolist(),
            "g_sensitivity_deg_h_per_g": model.gyro_g_sensitivity_deg_h_per_g.tolist(),
        },
    }


def model_from_dict(data: dict[str, Any], source: str = "") -> SensorModel:
    """Read the coefficient block; raise InputError naming the missing or bad key."""
    keys = (
        ("accelerometer", "bias"),
        ("accelerometer", "scale"),
        ("gyro", "scale"),
        ("gyro", "bias_deg_h"),
        ("gyro", "g_sensitivity_deg_h_per_g"),
    )
    values = []
    for section, key in keys:
        try:
            raw = data[section][key]
        except (KeyError, TypeError):
            raise InputError("missing key", source, field=f"{section}.{key}") from None
        try:
            arr = np.asarray(raw, dtype=float)
        except (TypeError, ValueError):
            raise InputError("not numeric", source, field=f"{section}.{key}") from None
        if not np.all(np.isfinite(arr)):
            raise InputError("contains a non-finite number", source, field=f"{section}.{key}")
        values.append(arr)
    try:
        return SensorModel(*values)
    except ValueError as exc:
        raise InputError(str(exc), source) from None


def read_json(path: str | Path) -> dict[str, Any]:
    """Load a JSON file with errors that name it."""
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", path, exc.lineno) from None
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc}", path) from None
    if not isinstance(data, dict):
        raise InputError("expected a JSON object at the top level", path)
    return data


def read_calibration(path: str | Path) -> tuple[SensorModel, dict[str, Any]]:
    """Read ``cal.json``: the sensor model and the whole document (noise, site, checks)."""
    data = read_json(path)
    if data.get("format") != FORMAT:
        raise InputError(
            f"not a boretrace calibration (format must be {FORMAT!r})", path, field="format"
        )
    if data.get("version") != VERSION:
        raise InputError(
            f"unsupported version {data.get('version')!r}; this reads {VERSION}",
            path,
            field="version",
        )
    return model_from_dict(data, str(path)), data
