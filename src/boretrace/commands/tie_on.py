"""``--tie-on`` and ``--tie-on-cov``: where a survey starts, and how well that point is known.

One parser for every command that places or propagates a survey from its tie-on
(``trajectory``, ``uncertainty``), so that the listing and the covariance start from the
same point by the same rule.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..inputs import parse_numbers

if TYPE_CHECKING:
    from ..trajectory.compute import TieOn
    from ..trajectory.survey import Survey

TIE_ON_COV_FIELDS = ("nn", "ee", "vv", "ne", "nv", "ev")
"""The order of ``--tie-on-cov``'s six numbers (m²), that of the covariance CSV."""


def parse_tie_on(text: str | None, survey: Survey, rotation_deg: float = 0.0) -> tuple[TieOn, str]:
    """The tie-on from --tie-on, or the default, and the rule used; InputError naming
    the option. ``rotation_deg``: the option's azimuth north minus the survey's.

    - default or ``surface``: vertical at MD 0 on the origin, minimum curvature down to
      the first station (the usual rule when the first station is deeper);
    - ``MD,INC,AZI,TVD,NORTH,EAST``: a full tie-on station, minimum curvature from it;
    - ``MD,TVD,NORTH,EAST``: a known point, straight along the first station's direction.
    """
    from ..trajectory.compute import SURFACE, SURFACE_RULE, TieOn

    if text is None or text.strip().lower() == "surface":
        return SURFACE, SURFACE_RULE
    expected = "MD,TVD,NORTH,EAST or MD,INC,AZI,TVD,NORTH,EAST (metres, degrees) or surface"
    try:
        values = parse_numbers(text)
    except ValueError:
        raise InputError(f"expected {expected}, got {text!r}", "--tie-on") from None
    if len(values) not in (4, 6) or not all(math.isfinite(v) for v in values):
        raise InputError(f"expected {expected}, got {text!r}", "--tie-on")
    md = values[0]
    if md > survey.md_m[0]:
        raise InputError(
            f"tie-on MD {md:g} m is below the first station ({survey.md_m[0]:g} m)",
            "--tie-on",
        )
    if len(values) == 4:
        return TieOn(*values), "known point, straight to the first station"
    _, inc, azi, tvd, north, east = values
    if not 0.0 <= inc <= 180.0:
        raise InputError(f"tie-on inclination {inc:g} deg must lie in [0, 180]", "--tie-on")
    survey_azi = float(np.mod(azi - rotation_deg, 360.0))
    return TieOn(md, tvd, north, east, inc, survey_azi), "tie-on station, minimum curvature"


def parse_tie_on_cov(text: str | None) -> np.ndarray | None:
    """The tie-on's covariance NN,EE,VV,NE,NV,EV (m²) from --tie-on-cov, checked finite and
    symmetric positive semi-definite; None where not given."""
    from ..uncertainty.propagate import check_tie_on_cov

    if text is None:
        return None
    expected = "six numbers NN,EE,VV,NE,NV,EV (m²)"
    try:
        values = parse_numbers(text)
    except ValueError:
        raise InputError(f"expected {expected}, got {text!r}", "--tie-on-cov") from None
    if len(values) != 6:
        raise InputError(f"expected {expected}, got {text!r}", "--tie-on-cov")
    return check_tie_on_cov(np.array(values), "--tie-on-cov", field=None)
