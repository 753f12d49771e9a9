"""The instrument's own error model, from what its calibration measured.

``boretrace-fog.yaml`` states the weighting functions of every sensor error of this
probe (docs/uncertainty.md, "boretrace-fog: derivation"); its magnitudes there are
generic defaults. :func:`tool_model_document` keeps those functions and sets each sensor
term's magnitude from one calibration (``cal.json``):

- systematic terms: the 1σ of the fitted coefficient (bias, scale factor, misalignment,
  g-sensitivity) converted to the sensed error it causes; with a temperature model, the
  largest 1σ of the fitted coefficient over the calibrated range, scaled up by the fit's
  √(χ²/dof) where the model does not explain the steps to their noise; and, where earlier
  calibrations of the same serial are given, the RMS change between consecutive ones
  (drift over one calibration interval), added in quadrature;
- random terms (per station, the module is powered for each measurement): the white-noise
  densities the fit's residuals give (the ARW and VRW of cal.json's ``noise`` block)
  over the station dwell; or, for the gyros, given the noise terms ``boretrace allan``
  fitted to a static log (``noise_terms.json``), its angle random walk over the dwell
  and its bias instability (as the bias's repeatability from one power-up to the next),
  in quadrature.

A transverse (X/Y) pair takes the RMS of its two axes, as the toolface-independent terms
assume one magnitude for both. The terms that are not the sensors' (depth, misalignment
of the probe in the hole, station spacing) keep the template's magnitudes, whose sources
docs/uncertainty.md gives term by term.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from ..earth import STANDARD_GRAVITY
from ..errors import InputError
from ..fileio import atomic_open
from .model import MODELS_DIR, ToolModel, read_model_file

TEMPLATE = MODELS_DIR / "boretrace-fog.yaml"
DEFAULT_DWELL_S = 60.0
"""Station dwell the random terms assume unless told otherwise (docs/conventions.md)."""

RAD_DEG = 180.0 / np.pi

# term → (coefficient key, element pairs (row, column) or axes, unit conversion)
_ACCEL = "accelerometer"
_GYRO = "gyro"
_SENSOR_TERMS: dict[str, tuple[str, str, tuple[tuple[int, ...], ...]]] = {
    # accelerometer bias, scale, misalignment (rows of the scale matrix: axis j senses k)
    "ABXY-TI1": (_ACCEL, "bias", ((0,), (1,))),
    "ABXY-TI2": (_ACCEL, "bias", ((0,), (1,))),
    "ABZ": (_ACCEL, "bias", ((2,),)),
    "ASXY-TI1": (_ACCEL, "scale", ((0, 0), (1, 1))),
    "ASXY-TI2": (_ACCEL, "scale", ((0, 0), (1, 1))),
    "ASXY-TI3": (_ACCEL, "scale", ((0, 0), (1, 1))),
    "ASZ": (_ACCEL, "scale", ((2, 2),)),
    "AMXY-A-TI1": (_ACCEL, "misalignment", ((0, 2), (1, 2))),
    "AMXY-A-TI2": (_ACCEL, "misalignment", ((0, 2), (1, 2))),
    "AMZ": (_ACCEL, "misalignment", ((2, 0), (2, 1))),
    "AMXY-TI1": (_ACCEL, "misalignment", ((0, 1), (1, 0))),
    "AMXY-TI2": (_ACCEL, "misalignment", ((0, 1), (1, 0))),
    "AMXY-TI3": (_ACCEL, "misalignment", ((0, 1), (1, 0))),
    # gyro bias, scale, misalignment, g-sensitivity (D_jk: gyro j, force along k)
    "GBXY-TI1": (_GYRO, "bias", ((0,), (1,))),
    "GBXY-TI2": (_GYRO, "bias", ((0,), (1,))),
    "GBZ": (_GYRO, "bias", ((2,),)),
    "GSXY-TI1": (_GYRO, "scale", ((0, 0), (1, 1))),
    "GSXY-TI2": (_GYRO, "scale", ((0, 0), (1, 1))),
    "GSXY-TI3": (_GYRO, "scale", ((0, 0), (1, 1))),
    "GSZ": (_GYRO, "scale", ((2, 2),)),
    "GMXY-A-TI1": (_GYRO, "misalignment", ((0, 2), (1, 2))),
    "GMXY-A-TI2": (_GYRO, "misalignment", ((0, 2), (1, 2))),
    "GMZ-TI1": (_GYRO, "misalignment", ((2, 0), (2, 1))),
    "GMZ-TI2": (_GYRO, "misalignment", ((2, 0), (2, 1))),
    "GMXY-TI1": (_GYRO, "misalignment", ((0, 1), (1, 0))),
    "GMXY-TI2": (_GYRO, "misalignment", ((0, 1), (1, 0))),
    "GMXY-TI3": (_GYRO, "misalignment", ((0, 1), (1, 0))),
    "GGXY-TI1": (_GYRO, "g", ((0, 0), (1, 1))),
    "GGXY-TI2": (_GYRO, "g", ((0, 0), (1, 1))),
    "GGXY-TI3": (_GYRO, "g", ((0, 0), (1, 1))),
    "GGXY-A-TI1": (_GYRO, "g", ((0, 2), (1, 2))),
    "GGXY-A-TI2": (_GYRO, "g", ((0, 2), (1, 2))),
    "GGZ": (_GYRO, "g", ((2, 2),)),
    "GGZ-XY": (_GYRO, "g", ((2, 0), (2, 1))),
    "GGXY-C-TI1": (_GYRO, "g", ((0, 1), (1, 0))),
    "GGXY-C-TI2": (_GYRO, "g", ((0, 1), (1, 0))),
    "GGXY-C-TI3": (_GYRO, "g", ((0, 1), (1, 0))),
}
_RANDOM_TERMS = {"AR-1": _ACCEL, "AR-2": _ACCEL, "GR": _GYRO}
_KEYS = {
    (_ACCEL, "bias"): "accelerometer.bias",
    (_ACCEL, "scale"): "accelerometer.scale",
    (_ACCEL, "misalignment"): "accelerometer.scale",
    (_GYRO, "bias"): "gyro.bias_deg_h",
    (_GYRO, "scale"): "gyro.scale",
    (_GYRO, "misalignment"): "gyro.scale",
    (_GYRO, "g"): "gyro.g_sensitivity_deg_h_per_g",
}


def calibration_sha256(path: str | Path) -> str:
    """sha256 of a calibration file's bytes (what names the model derived from it)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def model_name(serial: str | None, cal_sha256: str) -> str:
    """``boretrace-fog-<serial>-<first 8 hex of the calibration's sha256>``."""
    return f"boretrace-fog-{serial or 'unknown'}-{cal_sha256[:8]}"


def _array(doc: Mapping[str, Any], key: str, suffix: str, source: str) -> NDArray:
    section, name = key.split(".")
    try:
        value = np.asarray(doc[section][f"{name}{suffix}"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise InputError(
            f"the calibration has no {name}{suffix} (needed for the error model)",
            source,
            field=f"{section}.{name}{suffix}",
        ) from None
    if not np.isfinite(value).all() or (suffix == "_sigma" and (value < 0).any()):
        raise InputError(
            "expected finite, non-negative numbers", source, field=f"{section}.{name}{suffix}"
        )
    return value


def _thermal_sigma(doc: Mapping[str, Any], key: str, shape: tuple[int, ...]) -> NDArray | None:
    """A coefficient's 1σ over the calibrated temperature range, inflated by √(χ²/dof)."""
    entry = (doc.get("thermal") or {}).get("coefficients", {}).get(key)
    if not entry or "band_sigma_max" not in entry:
        return None
    band = np.asarray(entry["band_sigma_max"], dtype=float).reshape(shape)
    chi2 = np.asarray(entry.get("chi2_dof", np.ones(shape)), dtype=float).reshape(shape)
    return band * np.sqrt(np.maximum(chi2, 1.0))


def coefficient_sigmas(
    doc: Mapping[str, Any], source: str, earlier: Sequence[Mapping[str, Any]] = ()
) -> dict[str, NDArray]:
    """Per coefficient key, the 1σ of what the calibration leaves unknown in a survey, in
    the coefficient's own units: fit (or temperature model) σ ⊕ drift between
    consecutive calibrations (``earlier``, oldest first)."""
    out = {}
    for key in set(_KEYS.values()):
        value = _array(doc, key, "", source)
        sigma = _thermal_sigma(doc, key, value.shape)
        if sigma is None:
            sigma = _array(doc, key, "_sigma", source)
        history = [*(_array(e, key, "", source) for e in earlier), value]
        if len(history) > 1:
            steps = np.diff(np.stack(history), axis=0)
            sigma = np.hypot(sigma, np.sqrt(np.mean(steps**2, axis=0)))
        out[key] = sigma
    return out


def _relative(doc: Mapping[str, Any], key: str, sigma: NDArray, source: str) -> NDArray:
    """σ of a scale-matrix element as a fraction of its row's equivalent scale K_j."""
    rows = np.linalg.norm(_array(doc, key, "", source), axis=1)
    return sigma / rows[:, None]


def sensed_sigmas(
    doc: Mapping[str, Any], source: str, earlier: Sequence[Mapping[str, Any]] = ()
) -> dict[tuple[str, str], NDArray]:
    """The sensed errors per element, in the model's units: µg, ppm, deg, deg/h, deg/h/g."""
    c = coefficient_sigmas(doc, source, earlier)
    accel = _relative(doc, "accelerometer.scale", c["accelerometer.scale"], source)
    gyro = _relative(doc, "gyro.scale", c["gyro.scale"], source)
    accel_rows = np.linalg.norm(_array(doc, "accelerometer.scale", "", source), axis=1)
    bias_ug = c["accelerometer.bias"] / accel_rows / STANDARD_GRAVITY * 1e6
    return {
        (_ACCEL, "bias"): bias_ug,
        (_ACCEL, "scale"): accel * 1e6,
        (_ACCEL, "misalignment"): accel * RAD_DEG,
        (_GYRO, "bias"): c["gyro.bias_deg_h"],
        (_GYRO, "scale"): gyro * 1e6,
        (_GYRO, "misalignment"): gyro * RAD_DEG,
        (_GYRO, "g"): c["gyro.g_sensitivity_deg_h_per_g"],
    }


def allan_gyro_noise(noise_terms: Mapping[str, Any], source: str) -> tuple[float, float]:
    """(ARW deg/√h, bias instability deg/h), RMS over the channels, from the
    ``noise_terms.json`` of ``boretrace allan`` (a gyro log in deg/h); InputError naming
    the field where a channel lacks them or states other units."""
    channels = noise_terms.get("channels") if isinstance(noise_terms, Mapping) else None
    if not isinstance(channels, Mapping) or not channels:
        raise InputError(
            "expected the noise_terms.json of boretrace allan", source, field="channels"
        )
    arw, bi = [], []
    for name, entry in channels.items():
        for key, unit, out in (("angle_random_walk", "deg/√h", arw),
                               ("bias_instability", "deg/h", bi)):  # fmt: skip
            term = entry.get(key) if isinstance(entry, Mapping) else None
            value = term.get("value") if isinstance(term, Mapping) else None
            if not isinstance(value, int | float) or not np.isfinite(value) or value < 0:
                raise InputError("no finite, non-negative value", source, field=f"{name}.{key}")
            if term.get("unit") != unit:
                raise InputError(
                    f"expected {unit} (a gyro log in deg/h), got {term.get('unit')!r}",
                    source,
                    field=f"{name}.{key}.unit",
                )
            out.append(float(value))
    return float(np.sqrt(np.mean(np.square(arw)))), float(np.sqrt(np.mean(np.square(bi))))


def _noise(
    doc: Mapping[str, Any],
    source: str,
    dwell_s: float,
    gyro_allan: tuple[float, float] | None = None,
) -> dict[str, float]:
    """Per-station random errors over ``dwell_s``: accelerometer µg, gyro deg/h (RMS of axes)."""
    noise = doc.get("noise") or {}
    try:
        gyro = np.asarray(noise["gyro_density_deg_h_rts"], dtype=float)
        accel = np.asarray(noise["accel_density_ms2_rts"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise InputError(
            "the calibration has no noise densities (needed for the random terms)",
            source,
            field="noise",
        ) from None
    root = np.sqrt(dwell_s)
    gyro_sigma = float(np.sqrt(np.mean(gyro**2)) / root)
    if gyro_allan is not None:
        arw_deg_rth, bi_deg_h = gyro_allan
        gyro_sigma = float(np.hypot(arw_deg_rth * 60.0 / root, bi_deg_h))
    return {
        _ACCEL: float(np.sqrt(np.mean(accel**2)) / root / STANDARD_GRAVITY * 1e6),
        _GYRO: gyro_sigma,
    }


def _rms(values: NDArray, where: tuple[tuple[int, ...], ...]) -> float:
    return float(np.sqrt(np.mean([values[w] ** 2 for w in where])))


def tool_model_document(
    doc: Mapping[str, Any],
    source: str,
    cal_sha256: str,
    earlier: Sequence[Mapping[str, Any]] = (),
    dwell_s: float = DEFAULT_DWELL_S,
    serial: str | None = None,
    gyro_allan: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """The tool's error model (a model-file document, docs/uncertainty.md) from the
    calibration ``doc`` (read from ``source``); ``earlier``: earlier calibrations of the
    same serial, oldest first; ``serial`` where the calibration names none;
    ``gyro_allan``: (ARW deg/√h, bias instability deg/h) of :func:`allan_gyro_noise`;
    InputError naming a missing σ or a different serial."""
    serial = doc.get("tool_serial") or serial
    for k, e in enumerate(earlier):
        if e.get("tool_serial") != serial:
            raise InputError(
                f"earlier calibration {k + 1} is of serial {e.get('tool_serial')!r}, this one "
                f"of {serial!r}: the drift needs calibrations of one tool",
                source,
                field="tool_serial",
            )
    if not (np.isfinite(dwell_s) and dwell_s > 0):
        raise InputError(f"station dwell must be a positive number of seconds, got {dwell_s}")
    template = yaml.safe_load(TEMPLATE.read_text(encoding="utf-8"))
    sensed = sensed_sigmas(doc, source, earlier)
    noise = _noise(doc, source, dwell_s, gyro_allan)
    terms = []
    for term in template["terms"]:
        name = term["name"]
        term = dict(term)
        if name in _SENSOR_TERMS:
            sensor, kind, where = _SENSOR_TERMS[name]
            term["magnitude"] = _rms(sensed[(sensor, kind)], where)
            term["description"] = f"{term.get('description', name)}; from the calibration"
        elif name in _RANDOM_TERMS:
            term["magnitude"] = noise[_RANDOM_TERMS[name]]
            how = (
                "Allan ARW over the dwell and bias instability"
                if gyro_allan is not None and _RANDOM_TERMS[name] == _GYRO
                else f"calibration noise density over {dwell_s:g} s"
            )
            term["description"] = f"{term.get('description', name)}; {how}"
        terms.append(term)
    drift = f", drift over {len(earlier)} earlier calibration(s)" if earlier else ""
    return {
        "name": model_name(serial, cal_sha256),
        "description": (
            f"boretrace FOG probe serial {serial or 'unknown'}: sensor magnitudes from "
            f"calibration sha256:{cal_sha256[:16]}"
            + (" (temperature model)" if doc.get("thermal") else "")
            + drift
        ),
        "reference": "docs/uncertainty.md (boretrace-fog derivation; the tool's own model)",
        "tie_on": template.get("tie_on", "rev4"),
        "parameters": template.get("parameters", {}),
        "provenance": {
            "calibration_sha256": cal_sha256,
            "tool_serial": serial,
            "created": doc.get("created"),
            "station_dwell_s": dwell_s,
            "earlier_calibrations": len(earlier),
            "gyro_noise": "allan noise terms (ARW, bias instability)"
            if gyro_allan is not None
            else "calibration fit residuals (white noise)",
        },
        "terms": terms,
    }


def write_tool_model(path: str | Path, document: Mapping[str, Any]) -> None:
    """Write the model document as YAML (atomically)."""
    with atomic_open(path) as handle:
        handle.write(
            "# The error model of one boretrace FOG probe, derived from its calibration by\n"
            "# boretrace (docs/uncertainty.md, 'The tool's own model'). Magnitudes are 1 sigma.\n"
        )
        yaml.safe_dump(json.loads(json.dumps(document)), handle, sort_keys=False)


def tool_model_for(
    cal_path: str | Path, serial: str | None = None, dwell_s: float = DEFAULT_DWELL_S
) -> ToolModel:
    """The tool's model derived from the calibration at ``cal_path``, kept beside it as
    ``<model name>.yaml`` (written on first use; the same bytes every time, since the
    model is a pure function of the calibration)."""
    from ..calfile import read_json

    cal_path = Path(cal_path)
    doc = read_json(cal_path)
    document = tool_model_document(doc, str(cal_path), calibration_sha256(cal_path), (),
                                   dwell_s, serial)  # fmt: skip
    path = cal_path.parent / f"{document['name']}.yaml"
    if not path.is_file():
        write_tool_model(path, document)
    return read_model_file(path)
