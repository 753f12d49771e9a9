"""Tool error models as ISCWSA error-model JSON: the export validates against the schema,
welleng's interpreter computes ISCWSA well #1 from the exported ``iscwsa-mwd-rev5`` and
``boretrace-fog`` files as boretrace does (each difference is the one docs/uncertainty.md
explains, and the test reproduces it), an export reads back to the same covariances,
files welleng ships are imported, and every construct the format lacks is refused.

Well ISCWSA #1 is the Wellpath sheet of the ISCWSA MWD Rev4 example workbook
(tests/data/iscwsa, see tests/data/README.md), with boretrace's minimum-curvature TVD
(welleng computes the same; the workbook's TVD column is rounded to 0.01 m).
"""

from __future__ import annotations

import copy
import json
import warnings
from dataclasses import replace
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from click.testing import CliRunner
from referencing import Registry, Resource
from test_uncertainty_peers import well as bench_well
from test_uncertainty_rev4 import FIELD, SITE, WORKBOOK, read_workbook, wellpath

from boretrace.cli import main
from boretrace.earth import Site
from boretrace.errors import InputError
from boretrace.trajectory.compute import SURFACE, first_station_offset
from boretrace.trajectory.mincurve import minimum_curvature
from boretrace.trajectory.survey import make_survey
from boretrace.uncertainty.expr import compile_expression
from boretrace.uncertainty.iscwsa_json import (
    SCHEMA_BASE,
    SCHEMA_DIR,
    XCL_TERMS,
    XCL_TORTUOSITY_DEFAULT,
    export_document,
    formula_from_iscwsa,
    formula_to_iscwsa,
    schema_errors,
    write_document,
)
from boretrace.uncertainty.model import (
    BASE_NAMES,
    load_model,
    model_from_dict,
    read_model_file,
)
from boretrace.uncertainty.propagate import (
    accumulate,
    full_matrix,
    position_covariance,
    survey_error_vectors,
)

we = pytest.importorskip("welleng")
from welleng.errors.interpreter import evaluate_formula  # noqa: E402

WELLENG_ERRORS = Path(we.__file__).parent / "errors"
EXPORTABLE = ["iscwsa-mwd-rev4", "iscwsa-mwd-rev5", "GYRO-NS", "boretrace-fog"]


@pytest.fixture(scope="module")
def iscwsa1():
    survey, _ = wellpath(read_workbook(WORKBOOK))
    return survey


def bench():
    md, inc, azi = bench_well()
    return make_survey("bench", md, inc, azi, np.arange(len(md)) + 2, north_reference="true")


def welleng_survey(survey, model, tie_on_header: bool = False, latitude: float = 60.0):
    """welleng's Survey of ``survey`` under ``model`` (an ISCWSA JSON dict); with
    ``tie_on_header`` the header says the first station is a tie-on that carries no
    error, with the first-station allowance of the model's framework."""
    options = {}
    if tie_on_header:  # the allowance as welleng decides it for a surface station
        meta = model["metadata"]
        revision = meta.get("revision_number")
        rev5 = str(meta.get("framework", "")).lower().startswith("iscwsa") and (
            revision is None or revision >= 5
        )
        options = {"tie_on": True, "first_station_allowance": rev5}
    header = we.survey.SurveyHeader(
        latitude=latitude,
        longitude=0.0098,
        b_total=50000.0,
        dip=72.0,
        declination=-4.0,
        G=9.80665,
        azi_reference="true",
        **options,
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpy's 0/0 at vertical stations
        result = we.survey.Survey(
            md=survey.md_m,
            inc=survey.inc_deg,
            azi=survey.azi_deg,
            header=header,
            error_model=model,
        )
    assert result.err.errors.dropped_terms == []
    return result


def relative(mine, theirs) -> float:
    """Largest difference over the largest entry of the reference (0 for two zeros)."""
    scale = np.max(np.abs(theirs))
    return float(np.max(np.abs(mine - theirs)) / scale) if scale else float(np.max(np.abs(mine)))


# --- the schema ---------------------------------------------------------------------


def wellengs_validator():
    """A validator over welleng's own copy of the schema files."""
    root = WELLENG_ERRORS / "iscwsa_schema"
    resources = [
        (
            SCHEMA_BASE + p.relative_to(root).as_posix(),
            Resource.from_contents(json.loads(p.read_text())),
        )
        for p in root.rglob("*.json")
    ]
    schema = json.loads((root / "draft.json").read_text())
    cls = jsonschema.validators.validator_for(schema)
    return cls(
        schema, registry=Registry().with_resources(resources), format_checker=cls.FORMAT_CHECKER
    )


def test_vendored_schema_is_the_one_welleng_ships():
    ours = {p.relative_to(SCHEMA_DIR): p.read_bytes() for p in SCHEMA_DIR.rglob("*.json")}
    root = WELLENG_ERRORS / "iscwsa_schema"
    theirs = {p.relative_to(root): p.read_bytes() for p in root.rglob("*.json")}
    assert ours == theirs and len(ours) == 12


@pytest.mark.parametrize("name", EXPORTABLE)
def test_export_validates_against_the_schema(name):
    document = export_document(load_model(name))
    assert list(wellengs_validator().iter_errors(document)) == []
    assert schema_errors(document) == []
    assert [t["name"] for t in document["terms"]] == [t.name for t in load_model(name).terms]


def test_the_schema_check_catches_a_bad_document():
    document = export_document(load_model("boretrace-fog"))
    for path, value, where in [
        (("terms", 1, "units"), "-", "terms/1/units"),
        (("metadata", "revision_date"), "2026-13-40", "metadata/revision_date"),
        (("parameters", "inc_max"), 89.5, "parameters/inc_max"),
        (("metadata", "framework"), "ISCWSA Rev9", "metadata/framework"),
    ]:
        bad = copy.deepcopy(document)
        target = bad
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
        assert any(e.startswith(where) for e in schema_errors(bad)), where
        assert list(wellengs_validator().iter_errors(bad))
    del document["hash_value"]
    assert schema_errors(document) == ["(top): 'hash_value' is a required property"]


# --- welleng computes well ISCWSA #1 from the exports -------------------------------


def test_welleng_computes_the_rev5_export_as_boretrace_does(iscwsa1):
    """iscwsa-mwd-rev5 on well ISCWSA #1: welleng's interpreter from the exported file
    against boretrace, every term at every station. The one difference: from a survey
    that starts at MD 0 welleng puts the DRFR variance at the surface station (the Rev5
    workbook puts none there); with the header saying the first station is a tie-on,
    nothing differs."""
    model = load_model("iscwsa-mwd-rev5")
    document = export_document(model)
    ours = position_covariance(iscwsa1, model, SITE, FIELD)
    theirs = welleng_survey(iscwsa1, document)
    for k, name in enumerate(ours.names):
        mine, ref = full_matrix(ours.per_term[k]), theirs.err.errors.errors[name].cov_NEV
        assert relative(mine[1:], ref[1:]) < 1e-12, name
        if name != "DRFR":
            assert np.all(ref[0] == 0.0), name
    surface = theirs.cov_nev[0] - full_matrix(ours.nev)[0]
    assert np.allclose(surface, np.diag([0.0, 0.0, 0.35**2]), rtol=0, atol=1e-15)
    assert relative(full_matrix(ours.nev)[1:], theirs.cov_nev[1:]) < 1e-12
    tied = welleng_survey(iscwsa1, document, tie_on_header=True)
    assert relative(full_matrix(ours.nev), tied.cov_nev) < 1e-12


def mincurve_tvd(survey):
    """TVD by minimum curvature from the trajectory's surface tie-on (what
    position_covariance uses by default)."""
    start = first_station_offset(survey, SURFACE)
    pos, _ = minimum_curvature(survey.md_m, survey.inc_deg, survey.azi_deg, start)
    return pos[:, 2]


def welleng_rules(
    survey, model, vertical_station_one_rev4: bool, tortuosity: float = XCL_TORTUOSITY_DEFAULT
):
    """boretrace's per-term and total covariance with welleng's three rules where they
    differ from boretrace's (docs/uncertainty.md, *ISCWSA error-model JSON*):

    - DRFR-like terms (a depth weight at MD 0) carry their depth error at a surface
      station;
    - XCLA/XCLH use welleng's ``tortuosity``: its default 0.000572615 rad/m where the file
      has no ``XCLTortuosity`` (a schema-valid file has no place for the model's own);
    - a vertical station 1 of a singular-form term carries e* over ΔD₁ (Rev5, eq. 34,
      unless the model's name ends in "rev4") and e over ΔD₁ + ½ΔD₂ (eq. 33, always).
    """
    if "xcl_tortuosity" in model.parameters:
        parameters = {**model.parameters, "xcl_tortuosity": tortuosity}
        model = replace(model, parameters=parameters)
    welleng_model = model
    e, estar = survey_error_vectors(survey, welleng_model, SITE, mincurve_tvd(survey), FIELD)
    md = survey.md_m
    if md[0] == 0.0:
        inc, azi = np.radians(survey.inc_deg[0]), np.radians(survey.azi_deg[0])
        tangent = np.array([np.sin(inc) * np.cos(azi), np.sin(inc) * np.sin(azi), np.cos(inc)])
        surface = {
            **model.parameters,
            "md": 0.0,
            "tvd": 0.0,
            "md_prev": 0.0,
            "inc": inc,
            "azi": azi,
            "inc_prev": inc,
            "azi_prev": azi,
            "latitude": np.radians(60.0),
            "gravity": 9.80665,
            "earth_rate": 7.292115e-5 * 3600.0,
        }
        for t, term in enumerate(model.terms):
            if not term.depth.is_zero:
                weight = float(np.asarray(term.depth(surface)).ravel()[0])
                estar[:, t, 0] = term.magnitude * weight * tangent
    if abs(survey.inc_deg[1]) < model.vertical_inc_limit_deg:
        d1, d2 = md[1] - md[0], md[2] - md[1]
        own = d1 if model.tie_on == "rev5" else d1 / 2
        own_welleng = d1 / 2 if vertical_station_one_rev4 else d1
        for t, term in enumerate(model.terms):
            if term.singular is not None and not term.tangential:
                estar[:, t, 1] *= own_welleng / own
                e[:, t, 1] *= (d1 + d2 / 2) / (own + d2 / 2)
    total, per_term = accumulate(e, estar, tuple(t.propagation for t in model.terms))
    return total, per_term


@pytest.mark.parametrize("name", ["boretrace-fog", "iscwsa-mwd-rev4"])
def test_welleng_computes_the_export_under_its_own_rules(iscwsa1, name):
    """boretrace-fog (and, alike, iscwsa-mwd-rev4) on well ISCWSA #1: welleng's
    interpreter from the exported file against boretrace, whatever the model's terms and
    first-station rule. Where the two differ,
    boretrace with welleng's rules (:func:`welleng_rules`) gives welleng's result to
    1e-12 at every station, term by term and in total; every other term agrees as it
    stands."""
    model = load_model(name)
    document = export_document(model)
    ours = position_covariance(iscwsa1, model, SITE, FIELD)
    theirs = welleng_survey(iscwsa1, document)
    vertical_rev4 = model.name.lower().split()[-1] == "rev4"
    total, per_term = welleng_rules(iscwsa1, model, vertical_rev4)
    explained = set()
    for k, name in enumerate(ours.names):
        ref = theirs.err.errors.errors[name].cov_NEV
        assert relative(full_matrix(per_term[k]), ref) < 1e-12, name
        if relative(full_matrix(ours.per_term[k]), ref) > 1e-12:
            explained.add(name)
    assert relative(full_matrix(total), theirs.cov_nev) < 1e-12
    # the differences are confined to the terms the three rules touch
    touched = {t.name for t in model.terms if not t.depth.is_zero and t.propagation == "random"}
    touched |= {t.name for t in model.terms if t.name in XCL_TERMS}
    touched |= {t.name for t in model.terms if t.singular is not None and not t.tangential}
    assert explained <= touched
    # and with the tie-on header and the model's own tortuosity only the vertical
    # station-1 rule remains
    tied = copy.deepcopy(document)
    if "xcl_tortuosity" in model.parameters:  # welleng's extension of the schema
        tied["parameters"]["XCLTortuosity"] = model.parameters["xcl_tortuosity"]
    theirs = welleng_survey(iscwsa1, tied, tie_on_header=True)
    for k, name in enumerate(ours.names):
        ref = theirs.err.errors.errors[name].cov_NEV
        same = relative(full_matrix(ours.per_term[k]), ref) < 1e-12
        assert same or (model.terms[k].singular is not None and model.tie_on == "rev4"), name


# --- round trip ---------------------------------------------------------------------


@pytest.mark.parametrize("name", EXPORTABLE)
@pytest.mark.parametrize("well", ["ISCWSA#1", "bench"])
def test_export_then_import_gives_the_same_covariances(name, well, iscwsa1, tmp_path):
    model = load_model(name)
    path = tmp_path / f"{name}.json"
    write_document(path, export_document(model))
    back = read_model_file(path)
    assert back.name == model.name and back.tie_on == model.tie_on
    assert back.inclination_limits_deg == model.inclination_limits_deg
    assert back.vertical_inc_limit_deg == model.vertical_inc_limit_deg
    for a, b in zip(model.terms, back.terms, strict=True):
        assert (a.name, a.unit, a.propagation, a.tangential) == (
            b.name,
            b.unit,
            b.propagation,
            b.tangential,
        )
        assert b.magnitude == pytest.approx(a.magnitude, rel=1e-15)
    survey = iscwsa1 if well == "ISCWSA#1" else bench()
    site = SITE if well == "ISCWSA#1" else Site(52.0, 0.0, 9.80665)
    wide = (0.0, 180.0)  # GYRO-NS stops at 89°, well ISCWSA #1 reaches 90°
    mine = position_covariance(survey, replace(model, inclination_limits_deg=wide), site, FIELD)
    again = position_covariance(survey, replace(back, inclination_limits_deg=wide), site, FIELD)
    assert relative(again.per_term, mine.per_term) < 1e-12
    assert relative(again.nev, mine.nev) < 1e-12


# --- formulas -----------------------------------------------------------------------

_NAMES = [
    "md",
    "tvd",
    "inc",
    "azi",
    "md_prev",
    "inc_prev",
    "azi_prev",
    "latitude",
    "gravity",
    "dip",
    "total_field",
    "azm",
    "earth_rate",
    "pi",
    "k1",
]
_FUNCS = ["sin", "cos", "tan", "sqrt", "abs", "exp", "atan", "min", "max"]


def random_formula(rng: np.random.Generator, depth: int = 0) -> str:
    """A random formula over boretrace's translatable grammar."""
    pick = rng.integers(0, 10 if depth < 4 else 3)
    if pick == 0:
        return str(rng.choice(_NAMES))
    if pick == 1:
        return repr(float(rng.choice([0.5, 2.0, 3.0, 1e-6, 0.25, 10.0])))
    if pick == 2:
        return f"-{random_formula(rng, depth + 1)}"
    if pick in (3, 4, 5, 6):
        op = rng.choice(["+", "-", "*", "/"])
        return f"({random_formula(rng, depth + 1)}) {op} ({random_formula(rng, depth + 1)})"
    if pick == 7:
        return f"({random_formula(rng, depth + 1)}) ** {rng.choice(['2', '0.25', '-1', '(-2)'])}"
    func = str(rng.choice(_FUNCS))
    args = [random_formula(rng, depth + 1) for _ in range(3 if func in ("min", "max") else 1)]
    return f"{func}({', '.join(args)})"


def test_translated_formulas_evaluate_alike_in_welleng():
    """500 random formulas: boretrace's value, welleng's interpreter on the exported text
    and boretrace on the re-imported text agree bit for bit (the tree, with its order of
    operations, is kept), parameters written as their values."""
    rng = np.random.default_rng(18)
    n = 7
    ns = {name: rng.uniform(0.1, 1.4, n) for name in ("inc", "azi", "inc_prev", "azi_prev", "azm")}
    ns |= {
        "md": np.linspace(30, 3000, n),
        "tvd": np.linspace(29, 2500, n),
        "md_prev": np.linspace(0, 2970, n),
        "latitude": 0.6,
        "gravity": 9.81,
        "dip": 1.2,
        "total_field": 50000.0,
        "earth_rate": 7.292115e-5 * 3600.0,
        "k1": -0.75,
    }
    bindings = {
        "MD": ns["md"],
        "TVD": ns["tvd"],
        "Inc": ns["inc"],
        "AzT": ns["azi"],
        "MDPrev": ns["md_prev"],
        "IncPrev": ns["inc_prev"],
        "AzTPrev": ns["azi_prev"],
        "Latitude": 0.6,
        "GField": 9.81,
        "Dip": 1.2,
        "BField": 50000.0,
        "AzM": ns["azm"],
    }
    allowed = BASE_NAMES | {"k1"}
    checked = raised = 0
    for _ in range(500):
        text = random_formula(rng)
        ours = np.broadcast_to(compile_expression(text, allowed)(ns), (n,))
        exported = formula_to_iscwsa(text, {"k1": -0.75})
        with np.errstate(all="ignore"):
            try:
                theirs = np.broadcast_to(np.asarray(evaluate_formula(exported, bindings)), (n,))
            except ZeroDivisionError:  # welleng: a number-only part divides by zero in Python
                raised += 1
                continue
        back = formula_from_iscwsa(exported, {})
        again = np.broadcast_to(compile_expression(back, allowed)(ns), (n,))
        np.testing.assert_array_equal(again, ours, err_msg=f"{text} -> {exported} -> {back}")
        # where boretrace has a value welleng has the same; where it has none (NaN, inf)
        # welleng has none either: NaN, inf, or, for a negative number to a fractional
        # power in plain Python scalars, a complex number
        finite = np.isfinite(ours)
        np.testing.assert_array_equal(theirs[finite], ours[finite], err_msg=f"{text} -> {exported}")
        none = theirs[~finite]
        assert np.all(~np.isfinite(none) | (np.imag(none) != 0)), f"{text} -> {exported}"
        checked += finite.sum()
    assert checked > 1500  # most values are finite: the comparison is not of NaNs
    assert raised < 25


# --- files welleng ships --------------------------------------------------------------


def test_import_of_wellengs_gyro_ns_file_matches_welleng():
    """welleng's own GYRO-NS.json (generated from the OWSG sheet; not schema-valid: unit
    "-", an XCLTortuosity parameter) read by boretrace and by welleng, every term at every
    station, on the bench well with a surface station in front (so station 1, at 15 m,
    is vertical) and the tie-on header. Framework ISCWSA Rev5: the rev5 rule, as
    welleng's at a surface station."""
    path = WELLENG_ERRORS / "iscwsa_json" / "owsg_a" / "GYRO-NS.json"
    model = read_model_file(path)
    assert model.tie_on == "rev5" and len(model) == 18
    assert model.parameters["NoiseReductionFactor"] == 1.0
    md, inc, azi = (np.r_[0.0, v] for v in bench_well())
    survey = make_survey("bench", md, inc, azi, np.arange(len(md)) + 2, north_reference="true")
    document = json.loads(path.read_text())
    theirs = welleng_survey(survey, document, tie_on_header=True, latitude=52.0)
    ours = position_covariance(survey, model, Site(52.0, 0.0, 9.80665))
    for k, name in enumerate(ours.names):
        ref = theirs.err.errors.errors[name].cov_NEV
        assert relative(full_matrix(ours.per_term[k]), ref) < 1e-10, name
    assert relative(full_matrix(ours.nev), theirs.cov_nev) < 1e-10


def test_import_of_wellengs_mwd_srgm_file_matches_welleng(iscwsa1):
    """welleng's MWD+SRGM.json (ISCWSA MWD Rev5.11) on well ISCWSA #1: boretrace's import
    against welleng's interpreter on the same file, with the tie-on header (no DRFR at
    the surface station), every term at every station."""
    path = WELLENG_ERRORS / "iscwsa_json" / "owsg_a" / "MWD+SRGM.json"
    model = read_model_file(path)
    assert model.tie_on == "rev5" and len(model) == 35 and model.magnetic
    ours = position_covariance(iscwsa1, model, SITE, FIELD)
    theirs = welleng_survey(iscwsa1, json.loads(path.read_text()), tie_on_header=True)
    for k, name in enumerate(ours.names):
        ref = theirs.err.errors.errors[name].cov_NEV
        assert relative(full_matrix(ours.per_term[k]), ref) < 1e-10, name
    assert relative(full_matrix(ours.nev), theirs.cov_nev) < 1e-10


# --- what the format cannot hold ----------------------------------------------------


def one_term_model(**term):
    spec = {"name": "T1", "magnitude": 0.1, "unit": "deg", "propagation": "systematic", **term}
    return model_from_dict({"name": "m", "parameters": {"k": 2.0}, "terms": [spec]}, "m.yaml")


@pytest.mark.parametrize(
    ("term", "field", "words"),
    [
        ({"azimuth": "where(inc > 0.1, 1, 0)"}, "T1.azimuth", "where()"),
        ({"azimuth": "cumsum(md - md_prev)"}, "T1.azimuth", "cumsum()"),
        ({"inclination": "mod(azi, pi)"}, "T1.inclination", "mod()"),
        ({"inclination": "atan2(inc, azi)"}, "T1.inclination", "atan2()"),
        ({"inclination": "sign(azi - pi)"}, "T1.inclination", "sign()"),
        ({"azimuth": "(inc > 0.1) * k"}, "T1.azimuth", "comparison"),
        ({"azimuth": "declination * 2"}, "T1.azimuth", "'declination'"),
        ({"inclination": "inc - inc_prev", "interval": "tangential"}, "T1.interval", "tangential"),
        (
            {"azimuth": "1", "singular": {"north": "where(inc < 1, 1, 0)"}},
            "T1.singular.north",
            "where()",
        ),
    ],
)
def test_export_refuses_what_the_format_cannot_hold(term, field, words):
    with pytest.raises(InputError) as caught:
        export_document(one_term_model(**term))
    assert caught.value.field == field and words in str(caught.value), str(caught.value)


def test_export_refuses_the_continuous_gyro_model_by_term():
    with pytest.raises(InputError) as caught:
        export_document(load_model("GYRO-NS-CT"))
    assert caught.value.field == "GXY-GD.azimuth"


def test_export_refuses_an_inclination_range_without_a_whole_degree():
    model = replace(one_term_model(inclination="1"), inclination_limits_deg=(10.2, 10.8))
    with pytest.raises(InputError) as caught:
        export_document(model)
    assert caught.value.field == "inclination_limits_deg"


def test_export_of_a_non_integer_range_narrows_it_and_keeps_it_exactly(tmp_path):
    model = replace(one_term_model(inclination="1"), inclination_limits_deg=(0.5, 84.5))
    document = export_document(model)
    assert document["parameters"] == {"inc_min": 1, "inc_max": 84}
    path = tmp_path / "m.json"
    write_document(path, document)
    assert read_model_file(path).inclination_limits_deg == (0.5, 84.5)


def exported_file(tmp_path, change) -> Path:
    document = export_document(load_model("GYRO-NS"))
    change(document)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(document))
    return path


def _set(key, value, term=12):
    return lambda d: d["terms"][term].__setitem__(key, value)


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        (_set("azimuth_formula", "Sin(TF) / EarthRate"), "AXYZ-ZB.azimuth_formula", "'TF'"),
        (_set("azimuth_formula", "Foo(Inc)"), "AXYZ-ZB.azimuth_formula", "'Foo'"),
        (_set("azimuth_formula", "Sin(Inc) +"), "AXYZ-ZB.azimuth_formula", "does not parse"),
        (_set("azimuth_formula", "Inc > 1"), "AXYZ-ZB.azimuth_formula", "Compare"),
        (_set("azimuth_formula", ""), "AXYZ-ZB.azimuth_formula", "formula text"),
        (_set("units", "furlong"), "AXYZ-ZB.units", "unknown unit"),
        (_set("inc_max_deg", 15), "AXYZ-ZB.inc_max_deg", "gating"),
        (_set("colour", "red"), "AXYZ-ZB.colour", "unknown key"),
        (_set("value", -1.0), "AXYZ-ZB.magnitude", "negative"),
        (_set("propagation_mode", "Sometimes"), "AXYZ-ZB.propagation", "propagation"),
        (lambda d: d["terms"][12].pop("value"), "AXYZ-ZB.value", "missing"),
        (lambda d: d.__setitem__("terms", []), "terms", "non-empty"),
        (
            _set("azimuth_formula", "-" * 100000 + "Inc"),
            "AXYZ-ZB.azimuth_formula",
            "deep",
        ),
        (_set("value", "0.3"), "AXYZ-ZB.magnitude", "finite number"),
        (
            lambda d: d["metadata"]["tags"].append("boretrace:vertical_inc_limit_deg=x"),
            "metadata.tags",
            "not a number",
        ),
        (lambda d: d["metadata"]["tags"].__setitem__(1, "boretrace:tie_on=rev9"), "tie_on", "rev9"),
        (lambda d: d["parameters"].__setitem__("mode", "fast"), "parameters.mode", "not a number"),
    ],
)
def test_import_refuses_a_bad_file_naming_term_and_field(tmp_path, change, field, words):
    path = exported_file(tmp_path, change)
    with pytest.raises(InputError) as caught:
        read_model_file(path)
    assert caught.value.field == field and words in str(caught.value), str(caught.value)
    assert caught.value.source == str(path)


# --- the command --------------------------------------------------------------------


def cli(*args, code=0):
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert result.exit_code == code, result.output + str(result.exception)
    assert "Traceback" not in result.output
    return result


def test_cli_export_import_and_a_json_model_in_uncertainty(tmp_path):
    exported, imported = tmp_path / "fog.json", tmp_path / "fog.yaml"
    out = cli("error-model", "export", "boretrace-fog", "--format", "iscwsa-json", "-o", exported)
    assert "framework ISCWSA Rev4" in out.output
    assert schema_errors(json.loads(exported.read_text())) == []
    cli("error-model", "import", exported, "-o", imported)
    assert imported.read_text().startswith("# boretrace tool model")
    survey = tmp_path / "s.csv"
    survey.write_text("md_m,inc_deg,azi_deg\n0,0,0\n600,15,40\n900,20,45\n1200,25,50\n")
    tables = []
    for model in ("boretrace-fog", exported, imported):
        target = tmp_path / f"c{len(tables)}.csv"
        cli("uncertainty", survey, "--model", model, "--latitude", 34, "-o", target)
        tables.append(np.loadtxt(target, delimiter=",", skiprows=1))
    assert np.allclose(tables[1], tables[0], rtol=1e-12, atol=0)
    assert np.allclose(tables[2], tables[0], rtol=1e-12, atol=0)
    again = tmp_path / "again.json"  # an exported file exports again, term for term
    cli("error-model", "export", exported, "-o", again)
    first, second = (json.loads(p.read_text())["terms"] for p in (exported, again))
    assert first == second


def test_cli_refuses_with_exit_2_and_writes_nothing(tmp_path):
    target = tmp_path / "ct.json"
    out = cli("error-model", "export", "GYRO-NS-CT", "-o", target, code=2)
    assert "GXY-GD.azimuth" in out.output and "where()" in out.output
    assert not target.exists()
    out = cli("error-model", "export", "no-such-model", "-o", target, code=2)
    assert "no built-in model" in out.output and not target.exists()
    bad = tmp_path / "bad.json"
    bad.write_text('{"metadata": {}, "terms": [}')
    out = cli("error-model", "import", bad, "-o", tmp_path / "m.yaml", code=2)
    assert "bad.json:1" in out.output and "not valid JSON" in out.output
    own = tmp_path / "own.json"
    own.write_text(json.dumps({"name": "x", "terms": []}))
    out = cli("error-model", "import", own, "-o", tmp_path / "m.yaml", code=2)
    assert "not an ISCWSA error-model document" in out.output
    assert not (tmp_path / "m.yaml").exists()
    out = cli("error-model", "import", bad, "-o", bad, code=2)  # the input is not replaced
    assert bad.read_text() == '{"metadata": {}, "terms": [}'


def test_an_edited_export_reads_the_edited_value(tmp_path):
    """A magnitude changed in the file after export is read as the file says (the tag
    with the original unit then no longer applies)."""
    document = export_document(load_model("boretrace-fog"))
    term = next(t for t in document["terms"] if t["name"] == "ABXY-TI1")
    term["value"] = 0.001
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(document))
    edited = next(t for t in read_model_file(path).terms if t.name == "ABXY-TI1")
    assert (edited.unit, edited.magnitude) == ("m/s2", 0.001)


def test_every_model_welleng_ships_imports_or_is_refused_by_name(iscwsa1):
    """All of welleng's shipped ISCWSA JSON models (OWSG sets A and B, 101 files): each
    either imports and then gives, on well ISCWSA #1 (up to the model's inclination
    limit), welleng's own result from the same file to 1e-12 once boretrace applies
    welleng's rules (:func:`welleng_rules`), or is refused naming the term and the
    continuous-gyro recurrence variable it reads."""
    files = sorted((WELLENG_ERRORS / "iscwsa_json").rglob("*.json"))
    refused, compared = [], 0
    for path in files:
        try:
            model = read_model_file(path)
        except InputError as exc:
            assert "_Gyro_Drift" in str(exc) and exc.field.endswith("azimuth_formula"), str(exc)
            refused.append(path.name)
            continue
        lo, hi = model.inclination_limits_deg
        inside = (iscwsa1.inc_deg >= lo) & (iscwsa1.inc_deg < hi)
        n = len(inside) if inside.all() else int(np.argmin(inside))
        survey = make_survey(
            "ISCWSA#1", iscwsa1.md_m[:n], iscwsa1.inc_deg[:n], iscwsa1.azi_deg[:n],
            np.arange(n) + 2, north_reference="true",
        )  # fmt: skip
        document = json.loads(path.read_text())
        theirs = welleng_survey(survey, document)
        tortuosity = document["parameters"].get("XCLTortuosity", XCL_TORTUOSITY_DEFAULT)
        total, per_term = welleng_rules(survey, model, False, tortuosity)
        for k, term in enumerate(model.terms):
            ref = theirs.err.errors.errors[term.name].cov_NEV
            assert relative(full_matrix(per_term[k]), ref) < 1e-12, (path.name, term.name)
        assert relative(full_matrix(total), theirs.cov_nev) < 1e-12, path.name
        compared += n > 10
    assert len(files) == 101 and len(refused) == 6 and compared == 95
