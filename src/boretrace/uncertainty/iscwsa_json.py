"""Tool error models in the ISCWSA error-model JSON format, out and in.

The format is the schema of ISCWSA's ``error-models`` repository (vendored in
``iscwsa_schema/``, the copy welleng 0.30 ships): a model is metadata, the inclination
range and a list of terms, each with a magnitude and unit, a propagation mode and its
weighting functions as Excel-style formula strings (``Sin(Inc) / GField``) over the
survey variables (``MD``, ``Inc``, ``AzT`` …). :func:`export_document` translates a
:class:`~.model.ToolModel` into such a document, formula by formula, and refuses, naming
the term, every construct the format cannot hold; :func:`model_dict_from_iscwsa` reads a
document back into the tool-model dict of docs/uncertainty.md, which
:func:`~.model.model_from_dict` then checks. What maps to what, and what is refused, is
listed in docs/uncertainty.md (section *ISCWSA error-model JSON*).
"""

from __future__ import annotations

import ast
import datetime
import hashlib
import json
import math
import uuid
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import InputError
from .model import PROPAGATION, UNITS, Term, ToolModel

SCHEMA_DIR = Path(__file__).with_name("iscwsa_schema")
SCHEMA_BASE = "https://github.com/iscwsa/error-models/blob/main/schemas/"
"""The base URI of the schema files (their ``$id``), under which relative ``$ref``s
resolve."""

TAG = "boretrace"
"""The metadata tag of a boretrace export; ``boretrace:key=value`` tags carry what the
schema has no field for (tie-on rule, exact limits, original units, parameters)."""

_NAMES_OUT = {
    "md": "MD",
    "tvd": "TVD",
    "inc": "Inc",
    "azi": "AzT",
    "md_prev": "MDPrev",
    "inc_prev": "IncPrev",
    "azi_prev": "AzTPrev",
    "latitude": "Latitude",
    "gravity": "GField",
    "dip": "Dip",
    "total_field": "BField",
    "azm": "AzM",
    "pi": "pi",
}
"""boretrace formula names → ISCWSA/welleng variables (welleng 0.30 binds every one;
``earth_rate`` is written as its value, see :data:`EARTH_RATE_RAD_H`)."""

_NAMES_IN = {
    **{v: k for k, v in _NAMES_OUT.items()},
    "Gfield": "gravity",
    "Bfield": "total_field",
    "Lat": "latitude",
    "Pi": "pi",
    "Az": "azi",
    "AzPrev": "azi_prev",
    "EarthRate": "earth_rate",
}
"""ISCWSA variables (with the sheets' alternative spellings) → boretrace names. ``Az``
and ``AzPrev`` are read as true azimuth (the models need true north); ``EarthRate`` in
rad/h, as welleng binds it and as the sheets' deg/hr magnitudes need."""

_FUNCTIONS_OUT = {
    "sin": "Sin",
    "cos": "Cos",
    "tan": "Tan",
    "asin": "Asin",
    "acos": "Acos",
    "atan": "Atan",
    "sqrt": "Sqrt",
    "abs": "Abs",
    "exp": "Exp",
    "log": "Log",
    "min": "Min",
    "max": "Max",
}
_FUNCTIONS_IN = {v.lower(): k for k, v in _FUNCTIONS_OUT.items()} | {"sqr": "sqrt"}

EARTH_RATE_RAD_H = 7.292115e-5 * 3600.0
"""``earth_rate`` as exported: a number, since the variable ``EarthRate`` is rad/h in
welleng and the OWSG sheets but rad/s in ISCWSA's grammar notes."""

_UNITS_OUT = {
    "m": "m",
    "1/m": "1/m",
    "nT": "nT",
    "m/s2": "m/s2",
    "mg": "m/s2",
    "ug": "m/s2",
    "deg": "deg",
    "rad": "rad",
    "deg/h": "deg/hr",
    "deg/hr": "deg/hr",
    "deg/h/g": "deg/hr",
    "deg/sqrt(h)": "deg/hr",
    "deg.nT": "deg/nT",
    "-": "rad",
    "ppm": "rad",
}
"""boretrace units → the schema's unit list, chosen so that the value times welleng's
factor for the unit is the internal magnitude. The list has no dimensionless unit (``-``
and ppm are written as ``rad``, the SI coherent unit of a pure number), no per-g or
per-√h rate (written as ``deg/hr``, the formula carries the rest), and calls the
declination-times-field unit of the DBH terms ``deg/nT``."""

_UNITS_IN = {
    "m": "m",
    "1/m": "1/m",
    "nT": "nT",
    "m/s2": "m/s2",
    "deg": "deg",
    "rad": "rad",
    "deg/hr": "deg/h",
    "deg/nT": "deg.nT",
    "deg.nT": "deg.nT",
    "deg/sqr(hr)": "deg/sqrt(h)",
    "-": "-",
    "": "-",
}
"""Units read (the schema's list, and those welleng's own OWSG files use)."""

_MODES_OUT = {"random": "Random", "systematic": "Systematic", "well": "Well", "global": "Global"}

XCL_TERMS = {
    "XCLA": ("azimuth", "Max(Sin(Abs(AzT - AzTPrev)), {t} * (MD - MDPrev) / Sin(Inc))"),
    "XCLH": ("inclination", "Max(Abs(Inc - IncPrev), {t} * (MD - MDPrev))"),
}
"""The course-length terms of SPE 187249, which the format identifies by name (welleng
computes them by name; ISCWSA's library marks them "Tangential Calculation"): the field
and ISCWSA library text written for them, ``{t}`` the tortuosity, rad/m."""
XCL_TORTUOSITY_DEFAULT = 0.000572615
"""rad/m (1°/100 ft): the tortuosity welleng assumes where a file gives none."""

_TERM_KEYS = {
    "uuid",
    "name",
    "value",
    "units",
    "depth_factor",
    "inclination_factor",
    "azimuth_factor",
    "propagation_mode",
    "depth_formula",
    "inclination_formula",
    "azimuth_formula",
    "north_singularity",
    "east_singularity",
    "vertical_singularity",
    "hash_value",
}
_GATING_KEYS = {"inc_min_deg", "inc_max_deg", "carry_only", "carry_above_max"}
"""welleng's per-term inclination gating (continuous gyros): no boretrace equivalent."""
_PARAMETER_NAMES_IN = {
    "XCLTortuosity": "xcl_tortuosity",
    "noise_reduction_factor": "NoiseReductionFactor",
    "gxy_running_speed": "GXYRunningSpeed",
}
"""welleng's ``parameters`` entries → the names the formulas read."""
NOISE_REDUCTION_DEFAULT = 1.0
"""``NoiseReductionFactor`` where a file gives none (welleng's default; OWSG GYRO-NS
states none)."""
_WEIGHTS = (
    ("depth", "depth_formula"),
    ("inclination", "inclination_formula"),
    ("azimuth", "azimuth_formula"),
)
_SINGULAR = (
    ("north", "north_singularity"),
    ("east", "east_singularity"),
    ("vertical", "vertical_singularity"),
)


class Untranslatable(ValueError):
    """A formula construct with no ISCWSA-JSON form."""


# --- formulas out -------------------------------------------------------------------

_ATOM, _POWER, _UNARY = 5, 4, 3
_BINARY = {ast.Add: ("+", 1), ast.Sub: ("-", 1), ast.Mult: ("*", 2), ast.Div: ("/", 2)}
_REFUSED_FUNCTIONS = {
    "atan2": "atan2()",
    "sign": "sign()",
    "where": "where() (a per-station condition)",
    "cumsum": "cumsum() (a running sum along the survey)",
    "mod": "mod()",
}


def _number(value: float) -> str:
    """A finite number as formula text, always a float literal (``2.0``): welleng's
    interpreter evaluates numbers in Python, where an integer literal would make integer
    arithmetic (``Abs(2) ^ -1`` refused, ``10 ^ 30`` wrapping in numpy integers)."""
    return repr(float(value))


def _paren(text: str, need: bool) -> str:
    return f"({text})" if need else text


def _emit(node: ast.AST, constants: Mapping[str, float]) -> tuple[str, int]:
    """ISCWSA text of one node of a boretrace formula, and its precedence."""
    if isinstance(node, ast.Constant):
        return _number(float(node.value)), _ATOM
    if isinstance(node, ast.Name):
        if node.id in constants:
            value = float(constants[node.id])
            return (_number(value), _ATOM) if value >= 0 else (f"(-{_number(-value)})", _ATOM)
        if node.id == "earth_rate":
            return _number(EARTH_RATE_RAD_H), _ATOM
        if node.id not in _NAMES_OUT:
            raise Untranslatable(f"the name {node.id!r} (no ISCWSA variable)")
        return _NAMES_OUT[node.id], _ATOM
    if isinstance(node, ast.BinOp):
        left, lp = _emit(node.left, constants)
        right, rp = _emit(node.right, constants)
        if isinstance(node.op, ast.Pow):  # base and exponent must be primaries
            return f"{_paren(left, lp < _ATOM)} ^ {_paren(right, rp < _ATOM)}", _POWER
        symbol, prec = _BINARY[type(node.op)]
        # keep the tree exactly (a + (b + c) keeps its parentheses) and bracket signs
        left = _paren(left, lp < prec or lp == _UNARY)
        right = _paren(right, rp <= prec or rp == _UNARY)
        return f"{left} {symbol} {right}", prec
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.UAdd | ast.USub):
        operand, op = _emit(node.operand, constants)
        if isinstance(node.op, ast.UAdd):
            return operand, op
        return f"-{_paren(operand, op < _ATOM)}", _UNARY
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        name = node.func.id
        if name in _REFUSED_FUNCTIONS:
            raise Untranslatable(_REFUSED_FUNCTIONS[name])
        args = [_emit(a, constants)[0] for a in node.args]
        if name in ("min", "max"):  # welleng's Max/Min take two arguments
            text = args[0]
            for arg in args[1:]:
                text = f"{_FUNCTIONS_OUT[name]}({text}, {arg})"
            return text, _ATOM
        return f"{_FUNCTIONS_OUT[name]}({', '.join(args)})", _ATOM
    if isinstance(node, ast.Compare):
        raise Untranslatable("a comparison")
    if isinstance(node, ast.BoolOp | ast.UnaryOp):
        raise Untranslatable("a logical operator (and, or, not)")
    raise Untranslatable(f"{type(node).__name__}")


def formula_to_iscwsa(text: str, constants: Mapping[str, float]) -> str:
    """A boretrace formula (docs/uncertainty.md) as ISCWSA formula text; the model's
    parameters (``constants``) are written as their values. Raises
    :class:`Untranslatable` naming the first construct the format has no form for."""
    return _emit(ast.parse(text, mode="eval").body, constants)[0]


# --- formulas in --------------------------------------------------------------------


_ALLOWED_IN = (
    ast.Expression,
    ast.BinOp,
    ast.UnaryOp,
    ast.Constant,
    ast.Name,
    ast.Call,
    ast.Load,
    ast.Add,
    ast.Sub,
    ast.Mult,
    ast.Div,
    ast.Pow,
    ast.UAdd,
    ast.USub,
)


class _Importer(ast.NodeTransformer):
    """ISCWSA formula tree → boretrace formula tree (names and functions renamed)."""

    def __init__(self, parameters: Mapping[str, str]) -> None:
        self.parameters = parameters

    def visit_Name(self, node: ast.Name) -> ast.AST:
        if node.id == "RAD":
            return ast.BinOp(ast.Name("pi", ast.Load()), ast.Div(), ast.Constant(180))
        if node.id in _NAMES_IN:
            return ast.Name(_NAMES_IN[node.id], ast.Load())
        if node.id in self.parameters:
            return ast.Name(self.parameters[node.id], ast.Load())
        raise Untranslatable(f"the variable {node.id!r} (no boretrace quantity or parameter)")

    def visit_Call(self, node: ast.Call) -> ast.AST:
        if not isinstance(node.func, ast.Name) or node.func.id.lower() not in _FUNCTIONS_IN:
            raise Untranslatable(f"the function {ast.unparse(node.func)!r}")
        if node.keywords:
            raise Untranslatable("keyword arguments")
        args = [self.visit(a) for a in node.args]
        return ast.Call(ast.Name(_FUNCTIONS_IN[node.func.id.lower()], ast.Load()), args, [])


def formula_from_iscwsa(text: str, parameters: Mapping[str, str]) -> str:
    """ISCWSA formula text as a boretrace formula; ``parameters`` maps the file's
    parameter names to the model parameters that carry them."""
    try:
        tree = ast.parse(text.strip().replace("^", "**"), mode="eval")
    except SyntaxError as exc:
        raise Untranslatable(f"text that does not parse ({exc.msg})") from None
    except (RecursionError, MemoryError):
        raise Untranslatable("text nested too deeply") from None
    for node in ast.walk(tree):
        if not isinstance(node, _ALLOWED_IN):
            raise Untranslatable(f"the construct {type(node).__name__}")
        if isinstance(node, ast.Constant) and (
            isinstance(node.value, bool) or not isinstance(node.value, int | float)
        ):
            raise Untranslatable(f"the constant {node.value!r}")
    return ast.unparse(_Importer(parameters).visit(tree))


# --- schema -------------------------------------------------------------------------


@cache
def _validator() -> Any:
    import jsonschema
    from referencing import Registry, Resource

    resources = []
    for path in sorted(SCHEMA_DIR.rglob("*.json")):
        contents = json.loads(path.read_text(encoding="utf-8"))
        uri = SCHEMA_BASE + path.relative_to(SCHEMA_DIR).as_posix()
        resources.append((uri, Resource.from_contents(contents)))
    registry = Registry().with_resources(resources)
    root = json.loads((SCHEMA_DIR / "draft.json").read_text(encoding="utf-8"))
    cls = jsonschema.validators.validator_for(root)
    return cls(root, registry=registry, format_checker=cls.FORMAT_CHECKER)


def schema_errors(document: Any) -> list[str]:
    """Every way ``document`` breaks the ISCWSA schema, as ``path: message`` lines."""
    errors = sorted(_validator().iter_errors(document), key=lambda e: list(e.absolute_path))
    return [f"{'/'.join(map(str, e.absolute_path)) or '(top)'}: {e.message}" for e in errors]


def is_iscwsa_document(data: Any) -> bool:
    """Whether a parsed JSON document is an ISCWSA error model (not a boretrace one)."""
    return isinstance(data, Mapping) and "metadata" in data and "name" not in data


# --- export -------------------------------------------------------------------------


def _canonical(data: Any) -> bytes:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False).encode()


def _sha256(data: Any) -> str:
    return hashlib.sha256(_canonical(data)).hexdigest()


def _shortest(value: float, factor: float) -> float:
    """``value`` in a unit of ``factor``, with 15 significant digits where that still
    converts back to the same internal magnitude."""
    short = float(f"{value:.15g}")
    return short if short * factor == value * factor else value


def _term(term: Term, model: ToolModel, tags: list[str]) -> dict[str, Any]:
    """One exported term (without uuid and hash)."""
    if term.unit not in _UNITS_OUT:
        raise InputError(f"unit {term.unit!r} has no ISCWSA unit", model.source, field=term.name)
    unit = _UNITS_OUT[term.unit]
    factor = UNITS[_UNITS_IN[unit]]
    value = _shortest(term.magnitude / factor, factor)
    if _UNITS_IN[unit] != term.unit:  # record what the schema's unit list loses
        original = _shortest(term.magnitude / UNITS[term.unit], UNITS[term.unit])
        tags.append(f"{TAG}:unit:{term.name}={term.unit}:{original!r}")
    library = None
    if term.tangential:
        if term.name not in XCL_TERMS or term.code != term.name:
            raise InputError(
                "a tangential (course-length) interval has no ISCWSA-JSON form except the "
                "built-in XCLA and XCLH terms under their own names",
                model.source,
                field=f"{term.name}.interval",
            )
        library = XCL_TERMS[term.name]
    formulas = {}
    for ours, field in _WEIGHTS:
        if library is not None and ours == library[0]:  # the format defines it by name
            tortuosity = float(model.parameters["xcl_tortuosity"])
            formulas[field] = library[1].format(t=_number(tortuosity))
        else:
            formulas[field] = _field(getattr(term, ours).text, model, term.name, ours)
    singular = dict.fromkeys((f for _, f in _SINGULAR), None)
    if term.singular is not None:
        for (ours, field), expr in zip(_SINGULAR, term.singular, strict=True):
            singular[field] = _field(expr.text, model, term.name, f"singular.{ours}")
    return {
        "name": term.name,
        "value": value,
        "units": unit,
        "depth_factor": 0 if term.depth.is_zero else 1,
        "inclination_factor": 0 if term.inclination.is_zero else 1,
        "azimuth_factor": 0 if term.azimuth.is_zero else 1,
        "propagation_mode": _MODES_OUT[term.propagation],
        **formulas,
        **singular,
    }


def _field(text: str, model: ToolModel, term: str, field: str) -> str:
    try:
        return formula_to_iscwsa(text, model.parameters)
    except Untranslatable as exc:
        raise InputError(
            f"the {field} weighting function {text!r} has no ISCWSA-JSON form: {exc}",
            model.source,
            field=f"{term}.{field}",
        ) from None


def _tool_type(model: ToolModel) -> str:
    if model.magnetic:
        return "Magnetic"
    if any("earth_rate" in t.names for t in model.terms):
        return "Gyroscopic"
    return "Unknown"


def export_document(model: ToolModel) -> dict[str, Any]:
    """The ISCWSA error-model JSON document of ``model``, checked against the schema.

    Raises :class:`InputError` naming the term and field of the first construct the
    format cannot hold (docs/uncertainty.md lists them)."""
    tags = [TAG, f"{TAG}:tie_on={model.tie_on}"]
    tags.append(f"{TAG}:vertical_inc_limit_deg={model.vertical_inc_limit_deg!r}")
    lo, hi = model.inclination_limits_deg
    tags.append(f"{TAG}:inclination_limits_deg={lo!r},{hi!r}")
    tags += [f"{TAG}:parameter:{k}={float(v)!r}" for k, v in model.parameters.items()]
    terms = []
    for term in model.terms:
        core = _term(term, model, tags)
        digest = _sha256(core)
        terms.append(
            {
                "uuid": str(uuid.uuid5(uuid.NAMESPACE_URL, f"boretrace:term:{digest}")),
                **core,
                "hash_value": digest,
            }
        )
    parameters = {"inc_min": math.ceil(lo), "inc_max": math.floor(hi)}
    if not 0 <= parameters["inc_min"] <= parameters["inc_max"] <= 180:
        raise InputError(
            f"the inclination range {lo:g}-{hi:g} deg holds no whole degree in 0-180",
            model.source,
            field="inclination_limits_deg",
        )
    revision = 5 if model.tie_on == "rev5" else 4
    content = _sha256({"name": model.name, "parameters": parameters, "terms": terms})
    date = datetime.datetime.now(datetime.UTC).date()
    document = {
        "$schema": SCHEMA_BASE + "draft.json",
        "metadata": {
            "schema_uuid": "00000000-0000-0000-0000-000000000000",
            "model_uuid": str(uuid.uuid5(uuid.NAMESPACE_URL, f"boretrace:model:{content}")),
            "model_id": model.name,
            "short_name": model.name,
            "long_name": model.description or model.name,
            "revision_number": revision,
            "revision_date": date.isoformat(),
            "revision_comment": f"exported by boretrace {__version__} (ISCWSA framework "
            f"revision {revision}: first-station rule tie_on {model.tie_on})",
            "source": model.reference or "boretrace",
            "application": model.description or model.name,
            "tool_type": _tool_type(model),
            "author": f"boretrace {__version__}",
            "framework": f"ISCWSA Rev{revision}",
            "tags": list(dict.fromkeys(tags)),
        },
        "parameters": parameters,
        "terms": terms,
        "hash_function": "SHA256",
    }
    document["hash_value"] = _sha256(document)
    problems = schema_errors(document)
    if problems:  # a bug here, never the user's: say so rather than write a bad file
        raise InputError(f"the export breaks the ISCWSA schema: {problems[0]}", model.source)
    return document


# --- import -------------------------------------------------------------------------


def _tag_values(tags: list[Any]) -> dict[str, str]:
    prefix = f"{TAG}:"
    return {
        t[len(prefix) :].partition("=")[0]: t.partition("=")[2]
        for t in tags
        if isinstance(t, str) and t.startswith(prefix) and "=" in t
    }


def _tag_number(text: str, key: str, source: str) -> float:
    """A number carried by a ``boretrace:key=value`` tag."""
    try:
        return float(text)
    except ValueError:
        raise InputError(
            f"tag {TAG}:{key} holds {text!r}, not a number", source, field="metadata.tags"
        ) from None


def _need(mapping: Mapping[str, Any], key: str, source: str, where: str) -> Any:
    if key not in mapping:
        raise InputError(f"missing {key!r}", source, field=f"{where}{key}")
    return mapping[key]


def _model_parameters(
    data: Mapping[str, Any], tagged: Mapping[str, str], source: str
) -> tuple[dict[str, float], dict[str, str]]:
    """The model parameters (tags of a boretrace export, welleng's extra ``parameters``
    entries) and, for each formula variable that reads one, its parameter name."""
    values: dict[str, float] = {}
    for key, text in tagged.items():
        if key.startswith("parameter:"):
            values[key.removeprefix("parameter:")] = _tag_number(text, key, source)
    block = data.get("parameters") or {}
    if not isinstance(block, Mapping):
        raise InputError("parameters must be an object", source, field="parameters")
    variables = {}
    for key, value in block.items():
        if key in ("inc_min", "inc_max"):
            continue
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(
                f"parameter {key!r} is not a number ({value!r}): no boretrace equivalent",
                source,
                field=f"parameters.{key}",
            )
        name = _PARAMETER_NAMES_IN.get(key, key)
        values.setdefault(name, float(value))
        variables[key] = variables[name] = name
    return values, variables


def _import_term(
    spec: Any, k: int, variables: Mapping[str, str], tagged: Mapping[str, str], source: str
) -> dict[str, Any]:
    where = f"terms[{k}]."
    if not isinstance(spec, Mapping):
        raise InputError("each term must be an object", source, field=f"terms[{k}]")
    name = _need(spec, "name", source, where)
    where = f"{name}."
    gating = sorted(set(spec) & _GATING_KEYS)
    if gating:
        raise InputError(
            f"inclination gating ({', '.join(gating)}) has no boretrace form",
            source,
            field=f"{name}.{gating[0]}",
        )
    extra = sorted(k for k in set(spec) - _TERM_KEYS if not k.startswith("x_"))
    if extra:
        raise InputError(f"unknown key(s) {extra}", source, field=f"{name}.{extra[0]}")
    unit = _need(spec, "units", source, where)
    if unit not in _UNITS_IN:
        known = ", ".join(sorted(u for u in _UNITS_IN if u))
        raise InputError(f"unknown unit {unit!r} (known: {known})", source, field=f"{name}.units")
    value = _need(spec, "value", source, where)
    ours = {"name": name, "magnitude": value, "unit": _UNITS_IN[unit]}
    original = tagged.get(f"unit:{name}")
    if original and isinstance(value, int | float):
        old_unit, _, text = original.rpartition(":")
        old_value = _tag_number(text, f"unit:{name}", source)
        exported = value * UNITS[_UNITS_IN[unit]]
        if old_unit in UNITS and math.isclose(old_value * UNITS[old_unit], exported, rel_tol=1e-12):
            ours.update(magnitude=old_value, unit=old_unit)
    mode = str(_need(spec, "propagation_mode", source, where))
    ours["propagation"] = PROPAGATION.get(mode.lower(), mode)
    if name in XCL_TERMS:  # identified by name, as the format does
        ours["code"] = name
        return ours
    for key, field in _WEIGHTS:
        text = _import_formula(_need(spec, field, source, where), variables, source, name, field)
        if text != "0":  # a missing weighting function is 0 in the boretrace format
            ours[key] = text
    if any(spec.get(f) is not None for _, f in _SINGULAR):
        ours["singular"] = {
            key: _import_formula(spec.get(field) or "0", variables, source, name, field)
            for key, field in _SINGULAR
        }
    return ours


def _import_formula(
    text: Any, variables: Mapping[str, str], source: str, term: str, field: str
) -> str:
    if not isinstance(text, str) or not text.strip():
        raise InputError(f"expected formula text, got {text!r}", source, field=f"{term}.{field}")
    try:
        return formula_from_iscwsa(text, variables)
    except Untranslatable as exc:
        shown = text if len(text) <= 120 else text[:117] + "..."
        raise InputError(
            f"formula {shown!r} cannot be read: {exc}", source, field=f"{term}.{field}"
        ) from None


def model_dict_from_iscwsa(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    """The boretrace tool-model dict (docs/uncertainty.md) of an ISCWSA error-model
    document: terms by name, magnitude, unit and propagation, formulas translated;
    checked further by :func:`~.model.model_from_dict`."""
    metadata = data.get("metadata")
    if not isinstance(metadata, Mapping):
        raise InputError("metadata must be an object", source, field="metadata")
    tags = metadata.get("tags") or []
    tagged = _tag_values(tags if isinstance(tags, list) else [])
    values, variables = _model_parameters(data, tagged, source)
    terms = data.get("terms")
    if not isinstance(terms, list) or not terms:
        raise InputError("the model needs a non-empty list of terms", source, field="terms")
    if "NoiseReductionFactor" not in values and "NoiseReductionFactor" in json.dumps(terms):
        values["NoiseReductionFactor"] = NOISE_REDUCTION_DEFAULT
        variables["NoiseReductionFactor"] = "NoiseReductionFactor"
    built = [_import_term(t, k, variables, tagged, source) for k, t in enumerate(terms)]
    if any(t["name"] in XCL_TERMS for t in built):
        values.setdefault("xcl_tortuosity", XCL_TORTUOSITY_DEFAULT)
    framework = str(metadata.get("framework", ""))
    revision = metadata.get("revision_number")
    rev5 = framework == "ISCWSA Rev5" and (not isinstance(revision, int | float) or revision >= 5)
    out: dict[str, Any] = {
        "name": str(metadata.get("short_name") or metadata.get("model_id") or Path(source).stem),
        "description": str(metadata.get("long_name", "")),
        "reference": str(metadata.get("source", "")),
        "tie_on": tagged.get("tie_on", "rev5" if rev5 else "rev4"),
        "parameters": values,
        "terms": built,
    }
    block = data.get("parameters") or {}
    if "inclination_limits_deg" in tagged:
        out["inclination_limits_deg"] = [
            _tag_number(v, "inclination_limits_deg", source)
            for v in tagged["inclination_limits_deg"].split(",")
        ]
    elif "inc_min" in block or "inc_max" in block:
        out["inclination_limits_deg"] = [block.get("inc_min", 0), block.get("inc_max", 180)]
    if "vertical_inc_limit_deg" in tagged:
        out["vertical_inc_limit_deg"] = _tag_number(
            tagged["vertical_inc_limit_deg"], "vertical_inc_limit_deg", source
        )
    return out


def read_iscwsa_file(path: Path) -> dict[str, Any]:
    """The boretrace tool-model dict of an ISCWSA error-model JSON file."""
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", path, exc.lineno) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the file: {exc}", path) from None
    if not is_iscwsa_document(data):
        raise InputError("not an ISCWSA error-model document (no 'metadata')", path)
    return model_dict_from_iscwsa(data, str(path))


def write_model_yaml(path: Path, data: Mapping[str, Any]) -> None:
    """Write a tool-model dict as a boretrace model file (YAML), atomically."""
    import yaml

    from ..fileio import atomic_open

    with atomic_open(path) as handle:
        handle.write("# boretrace tool model (docs/uncertainty.md), imported from ISCWSA JSON\n")
        yaml.safe_dump(dict(data), handle, sort_keys=False, allow_unicode=True, width=100)


def write_document(path: Path, document: Mapping[str, Any]) -> None:
    """Write an exported document (UTF-8, indented), atomically."""
    from ..fileio import atomic_open

    with atomic_open(path) as handle:
        json.dump(document, handle, indent=2, ensure_ascii=False)
        handle.write("\n")
