"""Tool-model files, the safe formula language, and the propagation against constructed truth.

The propagation truth is built independently of the engine: the survey measurements are
perturbed as a term prescribes (every station together for correlated modes, one station
at a time for random ones) and positions are recomputed by balanced-tangential summation
(the position model of Williamson's derivatives, SPE 67616 A-4..A-6); the covariance is
then the outer products of the position changes. The first station is the tie-on and is
not perturbed (the ISCWSA Rev4 example workbook's rule, ``tie_on: rev4``).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from boretrace.earth import Site
from boretrace.errors import InputError
from boretrace.trajectory.survey import make_survey
from boretrace.uncertainty.ellipse import chi2_2d_scale, horizontal_ellipse
from boretrace.uncertainty.expr import MEMO, SHARED, ExpressionError, compile_expression
from boretrace.uncertainty.model import builtin_models, load_model, model_from_dict, read_model_file
from boretrace.uncertainty.propagate import MagneticField, full_matrix, position_covariance

SITE = Site(45.0, 0.0, 9.80665)
FIELD = MagneticField(60.0, 2.0, 48000.0)
NAMES = {"inc", "azi", "md", "x"}
PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def survey(md=None, inc=None, azi=None):
    md = np.array([100.0, 130, 175, 200, 260, 300, 390]) if md is None else np.asarray(md)
    inc = np.array([3.0, 8, 15, 22, 30, 41, 55]) if inc is None else np.asarray(inc)
    azi = np.array([10.0, 25, 40, 52, 61, 75, 80]) if azi is None else np.asarray(azi)
    return make_survey("<test>", md, inc, azi, np.arange(len(md)) + 2, north_reference="true")


def term(name, mode, **weights):
    return {"name": name, "magnitude": 1.0, "unit": "-", "propagation": mode, **weights}


# --- the formula language ---------------------------------------------------------------


def test_formulas_evaluate_like_numpy():
    x = np.array([0.1, 0.5, 1.2])
    ns = {"x": x, "inc": x[::-1]}
    cases = {
        "sin(x) * cos(inc) - tan(x) / 2": np.sin(x) * np.cos(x[::-1]) - np.tan(x) / 2,
        "-x**2 + sqrt(abs(x - 1))": -(x**2) + np.sqrt(np.abs(x - 1)),
        "max(1, x * 2, inc)": np.maximum(np.maximum(1, x * 2), x[::-1]),
        "where(x > 0.3 and x < 1, atan2(x, inc), -1)": np.where(
            (x > 0.3) & (x < 1), np.arctan2(x, x[::-1]), -1
        ),
        "cumsum(x)": np.cumsum(x),
        "pi / 2 + exp(log(x))": np.pi / 2 + x,
        "0 < x <= 0.5": (0 < x) & (x <= 0.5),
    }
    for text, expected in cases.items():
        assert np.allclose(compile_expression(text, NAMES)(ns), expected), text


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("sin(inc", "does not parse"),
        ("foo * 2", "unknown name 'foo'"),
        ("inc ^ 2", "write '**'"),
        ("__import__('os').system('true')", "unknown function"),
        ("inc.real", "Attribute is not allowed"),
        ("(lambda: 1)()", "unknown function"),
        ("'text'", "only numbers"),
        ("max(inc)", "at least 2"),
        ("sin(inc, azi)", "takes 1"),
        ("sin(x=inc)", "keyword"),
        ("[inc][0]", "not allowed"),
        ("inc == 1", "comparison Eq refused"),
        ("sin", "must be called"),
    ],
)
def test_bad_formulas_are_refused(text, fragment):
    with pytest.raises(ExpressionError, match=fragment.replace("(", r"\(").replace("*", r"\*")):
        compile_expression(text, NAMES)


# --- model files ----------------------------------------------------------------------


def test_builtin_models_load():
    names = builtin_models()
    assert {"iscwsa-mwd-rev4", "GYRO-NS", "GYRO-NS-CT", "boretrace-fog"} <= set(names)
    for name in names:
        model = load_model(name)
        assert len(model) > 0
        assert model.magnetic == name.startswith("iscwsa-mwd")
        assert model.tie_on == ("rev5" if name == "iscwsa-mwd-rev5" else "rev4")


@pytest.mark.parametrize("value", ["rev6", 5, None])
def test_bad_tie_on_is_refused_naming_file_and_field(tmp_path, value):
    path = tmp_path / "m.yaml"
    path.write_text(
        f"name: m\ntie_on: {json.dumps(value)}\nterms:\n"
        "  - {name: A, magnitude: 1, unit: m, propagation: R, depth: 1}\n"
    )
    with pytest.raises(InputError, match="tie_on must be one of rev4, rev5") as err:
        read_model_file(path)
    assert err.value.source == str(path) and err.value.field == "tie_on"


def test_tie_on_rev5_gives_station_one_the_whole_first_course():
    """Rev5: the inclination error of station 1 moves it by ΔD₁ ∂t/∂I (Rev4: ½ΔD₁)."""
    md = np.array([0.0, 40.0, 100.0])
    s = make_survey("<test>", md, [10.0, 10.0, 12.0], [30.0] * 3, [2, 3, 4], north_reference="true")
    doc = {"name": "m", "terms": [term("A", "random", inclination="1")]}
    rev4 = position_covariance(s, model_from_dict(doc, "<test>"), SITE)
    rev5 = position_covariance(s, model_from_dict({**doc, "tie_on": "rev5"}, "<test>"), SITE)
    assert np.all(rev5.nev[0] == 0.0)
    assert np.allclose(rev5.nev[1], 4.0 * rev4.nev[1], rtol=1e-12, atol=0)
    # station 2: e*₂ is the same; station 1's e spans ΔD₁ + ½ΔD₂ = 70 m (Rev4: 50 m)
    i, a = np.radians(10.0), np.radians(30.0)
    dt = np.array([np.cos(i) * np.cos(a), np.cos(i) * np.sin(a), -np.sin(i)])
    expected = (70.0**2 - 50.0**2) * np.array([dt[p] * dt[q] for p, q in PAIRS])
    assert np.allclose(rev5.nev[2] - rev4.nev[2], expected, rtol=1e-12, atol=1e-12)


def test_unknown_term_code_is_refused():
    data = {"name": "m", "terms": [{**term("A", "random"), "code": "NO-SUCH-CODE"}]}
    with pytest.raises(InputError, match="unknown term code 'NO-SUCH-CODE'") as err:
        model_from_dict(data, "model.yaml")
    assert err.value.source == "model.yaml" and err.value.field == "A.code"


@pytest.mark.parametrize(
    ("terms", "field", "fragment"),
    [
        ([term("A", "random", inclination="sin(inc")], "A.inclination", "does not parse"),
        ([term("A", "random", azimuth="dipp * 2")], "A.azimuth", "unknown name 'dipp'"),
        ([term("A", "random", depth=0, inclination=0)], "A", "every weighting function is zero"),
        ([term("A", "random")], "A", "no weighting function"),
        ([term("A", "sometimes", depth=1)], "A.propagation", "unknown propagation"),
        ([{**term("A", "random", depth=1), "unit": "furlong"}], "A.unit", "unknown unit"),
        ([{**term("A", "random", depth=1), "magnitude": "big"}], "A.magnitude", "finite number"),
        ([{**term("A", "random", depth=1), "magnitude": -1}], "A.magnitude", "negative"),
        ([term("A", "random", depth=1), term("A", "random", depth=1)], "A", "twice"),
        ([{**term("A", "random", depth=1), "colour": 3}], "A", "unknown key"),
        ([{**term("A", "random", depth=1), "code": "DREF"}], "A", "not both"),
        (
            [term("A", "random", depth=1, singular={"north": 1})],
            "A.depth",
            "singular (vertical) form",
        ),
        ([term("A", "random", inclination=1, interval="zigzag")], "A.interval", "interval"),
        (
            [{"name": "A", "code": "XCLA", "magnitude": 1, "unit": "-", "propagation": "r"}],
            "parameters",
            "xcl_tortuosity",
        ),
    ],
)
def test_bad_terms_name_the_term_and_field(terms, field, fragment):
    with pytest.raises(InputError, match=fragment.replace("(", r"\(").replace(")", r"\)")) as err:
        model_from_dict({"name": "m", "terms": terms}, "m.yaml")
    assert err.value.field == field
    assert err.value.source == "m.yaml"


def test_model_files_yaml_and_json(tmp_path):
    doc = {
        "name": "mine",
        "parameters": {"k": 2.0},
        "terms": [term("A", "systematic", inclination="k * sin(inc)")],
    }
    (tmp_path / "m.json").write_text(json.dumps(doc))
    (tmp_path / "m.yaml").write_text(
        "name: mine\nparameters: {k: 2.0}\nterms:\n"
        "  - {name: A, magnitude: 1, unit: '-', propagation: S, inclination: k * sin(inc)}\n"
    )
    a, b = read_model_file(tmp_path / "m.json"), load_model(str(tmp_path / "m.yaml"))
    s = survey()
    assert np.array_equal(
        position_covariance(s, a, SITE).per_term, position_covariance(s, b, SITE).per_term
    )
    (tmp_path / "bad.yaml").write_text("name: x\nterms: [\n")
    with pytest.raises(InputError, match="not valid YAML"):
        read_model_file(tmp_path / "bad.yaml")
    with pytest.raises(InputError, match="no built-in model"):
        load_model(str(tmp_path / "absent.yaml"))


def test_magnetic_model_needs_the_field():
    with pytest.raises(InputError, match="magnetic") as err:
        position_covariance(survey(), load_model("iscwsa-mwd-rev4"), SITE)
    assert err.value.source == "--dip"


def test_singular_term_without_vertical_form_is_refused():
    data = {"name": "m", "terms": [term("B", "systematic", azimuth="1 / sin(inc)")]}
    vertical = survey(inc=[0.0, 0, 0, 5, 10, 12, 14])
    # the first station (100 m) carries the course from the surface tie-on
    with pytest.raises(InputError, match="not finite at MD 100 m") as err:
        position_covariance(vertical, model_from_dict(data, "m.yaml"), SITE)
    assert err.value.field == "B.azimuth"


def test_inclination_outside_the_model_range_is_refused():
    steep = survey(inc=[3.0, 8, 15, 40, 70, 89.5, 92])
    with pytest.raises(InputError, match="outside the 0-89 deg range") as err:
        position_covariance(steep, load_model("GYRO-NS"), SITE)
    assert err.value.line == 7 and err.value.field == "inc_deg"


# --- propagation against constructed truth ---------------------------------------------


def balanced_positions(md, inc, azi):
    """Balanced-tangential station positions (independent of the engine)."""
    t = np.stack([np.sin(inc) * np.cos(azi), np.sin(inc) * np.sin(azi), np.cos(inc)], axis=-1)
    steps = 0.5 * np.diff(md)[:, None] * (t[:-1] + t[1:])
    return np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])


def truth(s, weights, mode):
    """Covariance (n, 3, 3) from perturbing the survey by the weights (n, 3) per mode."""
    md, inc, azi = s.md_m, np.radians(s.inc_deg), np.radians(s.azi_deg)
    h = 1e-5

    def shifted(mask):
        d = h * weights * mask[:, None]
        up = balanced_positions(md + d[:, 0], inc + d[:, 1], azi + d[:, 2])
        down = balanced_positions(md - d[:, 0], inc - d[:, 1], azi - d[:, 2])
        return (up - down) / (2 * h)

    n = len(md)
    if mode == "random":  # independent stations: sum of each one's position changes
        cov = np.zeros((n, 3, 3))
        for j in range(1, n):
            dr = shifted(np.arange(n) == j)
            cov += np.einsum("ka,kb->kab", dr, dr)
        return cov
    dr = shifted(np.arange(n) >= 1)
    return np.einsum("ka,kb->kab", dr, dr)


def test_correlated_modes_match_perturbed_positions():
    s = survey()
    inc, md = np.radians(s.inc_deg), s.md_m
    terms = [
        term("D", "systematic", depth="md"),
        term("I", "well", inclination="sin(inc) + 0.3"),
        term("A", "global", azimuth="cos(azi) * 2"),
        term("M", "systematic", depth="0.01 * md", inclination="0.2", azimuth="-0.5"),
    ]
    model = model_from_dict({"name": "m", "terms": terms}, "<t>")
    cov = position_covariance(s, model, SITE, tie_on=None)  # station 1 is the tie-on
    w = {
        "D": np.stack([md, 0 * md, 0 * md], -1),
        "I": np.stack([0 * md, np.sin(inc) + 0.3, 0 * md], -1),
        "A": np.stack([0 * md, 0 * md, np.cos(np.radians(s.azi_deg)) * 2], -1),
        "M": np.stack([0.01 * md, 0.2 + 0 * md, -0.5 + 0 * md], -1),
    }
    for k, name in enumerate(cov.names):
        expected = truth(s, w[name], "systematic")
        assert np.allclose(full_matrix(cov.per_term[k]), expected, rtol=1e-6, atol=1e-9), name


def test_random_mode_matches_perturbed_positions_station_by_station():
    s = survey()
    inc = np.radians(s.inc_deg)
    terms = [term("I", "random", inclination="cos(inc)"), term("D", "random", depth=1)]
    model = model_from_dict({"name": "m", "terms": terms}, "<t>")
    cov = position_covariance(s, model, SITE, tie_on=None)  # station 1 is the tie-on
    n = len(s)
    for k, (name, w) in enumerate(
        [
            ("I", np.stack([np.zeros(n), np.cos(inc), np.zeros(n)], -1)),
            ("D", np.stack([np.ones(n), np.zeros(n), np.zeros(n)], -1)),
        ]
    ):
        assert cov.names[k] == name
        assert np.allclose(full_matrix(cov.per_term[k]), truth(s, w, "random"), atol=1e-9), name


def test_survey_legs_decorrelate_systematic_terms_only():
    s = survey()
    terms = [term("S", "systematic", inclination=1), term("G", "global", inclination=1)]
    model = model_from_dict({"name": "m", "terms": terms}, "<t>")
    legs = np.array([0, 0, 0, 1, 1, 1, 1])
    one = position_covariance(s, model, SITE, tie_on=None)  # station 1 is the tie-on
    two = position_covariance(s, model, SITE, legs=legs, tie_on=None)
    assert np.array_equal(one.per_term[1], two.per_term[1])  # global ignores legs
    assert np.array_equal(one.per_term[0, :3], two.per_term[0, :3])  # first leg unchanged
    md, inc, azi = s.md_m, np.radians(s.inc_deg), np.radians(s.azi_deg)
    base = balanced_positions(md, inc, azi)
    h = 1e-7
    expected = np.zeros((len(md), 3, 3))
    for mask in (np.isin(np.arange(7), [1, 2]), np.arange(7) >= 3):
        dr = (balanced_positions(md, inc + h * mask, azi) - base) / h
        expected += np.einsum("ka,kb->kab", dr, dr)
    assert np.allclose(full_matrix(two.per_term[0]), expected, rtol=1e-6, atol=1e-9)


def test_singular_forms_are_the_vertical_limit():
    """Every built-in singular vector equals the regular formulas just off vertical.

    XCLA (tangential: e = e*) is compared up to the last vertical station: at the next
    one its azimuth change counts only if the previous station is off vertical by
    1e-6 rad or more (the Rev5 workbook's rule), which 2e-3 deg is."""
    md = np.arange(0.0, 301.0, 30.0)
    inc = np.r_[0.0, 0.0, 0.0, 0.0, 0.0, 2, 4, 6, 8, 10, 12]
    azi = np.r_[0.0, 35, 80, 140, 250, 300, 300, 300, 300, 300, 300]
    vertical = survey(md, inc, azi)
    near = survey(md, np.where(inc == 0, 2e-3, inc), azi)
    for name in builtin_models():
        model = load_model(name)
        field = FIELD if model.magnetic else None
        a = position_covariance(vertical, model, SITE, field).per_term
        b = position_covariance(near, model, SITE, field).per_term
        for k, t in enumerate(model.terms):
            if t.singular is not None:
                upto = 5 if t.tangential else len(md)
                diff, scale = np.abs(a[k, :upto] - b[k, :upto]), np.max(np.abs(b[k, :upto]))
                assert np.max(diff) / (scale + 1e-30) < 1e-4, (name, t.name)


# --- ellipse --------------------------------------------------------------------------


def test_horizontal_ellipse_from_a_known_covariance():
    # semi-axes 3 and 1 (1σ), major axis at 30° from north
    th = np.radians(30.0)
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    c = rot @ np.diag([9.0, 1.0]) @ rot.T
    nev6 = np.array([[c[0, 0], c[1, 1], 4.0, c[0, 1], 0.0, 0.0]])
    out = horizontal_ellipse(nev6, 0.95)
    k = np.sqrt(5.991464547107979)  # chi-square, 2 dof, 95 %
    assert out["semi_major_m"][0] == pytest.approx(3 * k)
    assert out["semi_minor_m"][0] == pytest.approx(1 * k)
    assert out["major_azi_deg"][0] == pytest.approx(30.0)
    assert chi2_2d_scale(0.3934693402873666) == pytest.approx(1.0)
    with pytest.raises(ValueError):
        chi2_2d_scale(1.0)


def test_memoised_calls_give_the_same_values():
    x = np.linspace(0.1, 1.0, 5)
    expr = compile_expression("sin(x) * cos(x) + sin(x) - sin(2 * x)", NAMES)
    memo: dict = {}
    assert np.array_equal(expr({"x": x, MEMO: memo}), expr({"x": x}))
    assert set(memo) >= {"sin(x)", "cos(x)", "sin(x) * cos(x)", "2 * x", "sin(2 * x)"}
    assert "x" not in memo and "2" not in memo


def test_memo_keeps_only_shared_subexpressions_when_told():
    x = np.linspace(0.1, 1.0, 5)
    first = compile_expression("sin(x) * cos(x) + 1", NAMES)
    second = compile_expression("sin(x) * cos(x) - cos(x)", NAMES)
    assert first.subexpressions == ("sin(x) * cos(x) + 1", "sin(x) * cos(x)", "sin(x)", "cos(x)")
    memo: dict = {}
    ns = {"x": x, MEMO: memo, SHARED: {"sin(x) * cos(x)", "cos(x)"}}
    assert np.array_equal(first(ns), np.sin(x) * np.cos(x) + 1)
    assert np.array_equal(second(ns), np.sin(x) * np.cos(x) - np.cos(x))
    assert set(memo) == {"sin(x) * cos(x)", "cos(x)"}


@pytest.mark.parametrize("with_legs", [False, True], ids=["one leg", "legs"])
@pytest.mark.parametrize("name", builtin_models())
def test_total_only_equals_the_sum_of_terms_over_many_blocks(name, with_legs):
    """The total-only path (compiled) works through blocks of stations, carrying the
    correlated running sums: 6000 stations with a vertical run (singular forms), short
    courses and an azimuth jump give the sum of the per-term covariances; so do survey
    legs that start inside and at the edge of a block (systematic terms restart, and
    merged constant azimuth terms stay within their propagation mode)."""
    md = np.cumsum(np.r_[0.0, np.tile([1.0, 5.0, 3.0], 2000)[:5999]])
    inc = np.clip((md - 300.0) / 20.0, 0.0, 60.0) + np.where(md > 2000.0, 10 * np.sin(md / 500), 0)
    azi = np.where(inc > 0, (30.0 + md / 50.0) % 360.0, 0.0)
    s = survey(md, inc, azi)
    legs = np.repeat([0, 1, 2, 3], [1000, 1000, 2000, 2000]) if with_legs else None
    model = load_model(name)
    field = FIELD if model.magnetic else None
    full = position_covariance(s, model, SITE, field, legs=legs)
    fast = position_covariance(s, model, SITE, field, legs=legs, per_term=False)
    assert np.allclose(fast.nev, full.per_term.sum(axis=0), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("name", ["boretrace-fog", "GYRO-NS-CT"])
def test_total_only_equals_the_sum_of_terms(name):
    s = survey(inc=[0.0, 0, 4, 9, 20, 35, 50])
    legs = np.array([0, 0, 1, 1, 1, 2, 2])
    model = load_model(name)
    full = position_covariance(s, model, SITE, legs=legs)
    fast = position_covariance(s, model, SITE, legs=legs, per_term=False)
    assert fast.per_term is None
    assert np.allclose(fast.nev, full.per_term.sum(axis=0), rtol=1e-12, atol=1e-15)
    assert np.allclose(full.nev, full.per_term.sum(axis=0), rtol=1e-12, atol=1e-15)
