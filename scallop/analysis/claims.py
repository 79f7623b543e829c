"""The paper's claims about its five scenarios (section V.A), encoded once, as data.

Each claim names the scenario it is about, the paper's words, the model's quantity that
tests it (with its unit), the paper's number where it gives one, the criterion in words and
the predicate that decides it. ``pipeline.tables.paper_claims`` turns them into the report's
table and the tests assert them on the same runs, so the two cannot disagree.

Thresholds, one per claim:

- "around X um": X is read off the paper's figures, which give no error bar; we accept a
  factor of 1.5 either way (``PAPER_FACTOR``), about the spread of a value read off a plot
  whose axis spans hundreds of micrometres;
- "negligible" / "net" displacement: the symmetric gait below 5 % of the asymmetric one, the
  asymmetric one above 10 times the symmetric one;
- theta constant: its largest net rotation over whole cycles, |theta(kT) - theta(0)|
  (``theta_drift_rad``), below 1e-10 rad, the solver's default absolute tolerance on the
  angle. The model's mirror symmetry leaves the body angle unforced, so any drift is
  numerical;
- speed "about 1-2 um/s": the paper's own range, 1 to 2 um/s, for the mean speed of the
  asymmetric run.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

Metrics = Mapping[str, Mapping[str, Any]]  #: scenario name -> run metrics

PAPER_FACTOR = 1.5  #: "around X": within X / 1.5 .. 1.5 X
NEGLIGIBLE_FRACTION = 0.05  #: symmetric / asymmetric displacement below this is negligible
NET_FACTOR = 10.0  #: the asymmetric displacement is "net" above this many symmetric ones
THETA_DRIFT_RAD = 1e-10  #: largest |theta(kT) - theta(0)| of a straight-line motion [rad]
SPEED_RANGE_UM_PER_S = (1.0, 2.0)  #: the paper's "about 1-2 um/s"


class Claim(NamedTuple):
    """One claim of the paper and how the model's runs are checked against it."""

    scenario: str  #: the scenario it is about ('all five' for every scenario)
    paper_words: str
    quantity: str  #: what ``value`` computes
    unit: str
    paper_value: float  #: the paper's number, NaN where it gives none
    criterion: str  #: ``holds`` in words
    value: Callable[[Metrics], float]  #: the model's number, from the metrics by scenario
    holds: Callable[[float], bool]


def _um(name: str) -> Callable[[Metrics], float]:
    return lambda m: m[name]["displacement_m"] * 1e6


def _ratio(num: str, den: str, metric: str = "displacement_m") -> Callable[[Metrics], float]:
    return lambda m: m[num][metric] / m[den][metric]


def _around(target: float) -> Callable[[float], bool]:
    return lambda value: target / PAPER_FACTOR <= value <= target * PAPER_FACTOR


CLAIMS: tuple[Claim, ...] = (
    Claim("symmetric", "negligible net displacement", "symmetric / asymmetric displacement",
          "1", math.nan, f"< {NEGLIGIBLE_FRACTION}", _ratio("symmetric", "asymmetric"),
          lambda r: r < NEGLIGIBLE_FRACTION),
    Claim("asymmetric", "net displacement", "asymmetric / symmetric displacement", "1", math.nan,
          f"> {NET_FACTOR:g}", _ratio("asymmetric", "symmetric"), lambda r: r > NET_FACTOR),
    Claim("high_mu0", "higher mu0 decreases the displacement",
          "high_mu0 / asymmetric displacement", "1", math.nan, "< 1",
          _ratio("high_mu0", "asymmetric"), lambda r: r < 1),
    Claim("high_mu0", "around 60 um in 100 s", "displacement at t_end", "um", 60.0,
          f"within a factor {PAPER_FACTOR} of 60 um (at t_end = 100 s)", _um("high_mu0"),
          _around(60.0)),
    Claim("low_n", "lower n increases the displacement", "low_n / asymmetric displacement", "1",
          math.nan, "> 1", _ratio("low_n", "asymmetric"), lambda r: r > 1),
    Claim("low_n", "around 200 um in 100 s", "displacement at t_end", "um", 200.0,
          f"within a factor {PAPER_FACTOR} of 200 um (at t_end = 100 s)", _um("low_n"),
          _around(200.0)),
    Claim("long_period", "greater displacement than T = 4 s",
          "long_period / asymmetric displacement", "1", math.nan, "> 1",
          _ratio("long_period", "asymmetric"), lambda r: r > 1),
    # The displacement at t_end depends on where in its cycle each run ends (the stroke's
    # excursion is about 100 um); the settled swimming speed does not, so check it too.
    Claim("long_period", "greater displacement than T = 4 s",
          "long_period / asymmetric settled speed", "1", math.nan, "> 1",
          _ratio("long_period", "asymmetric", "settled_speed_m_per_s"), lambda r: r > 1),
    Claim("all five", "theta stays constant (straight-line motion)",
          "largest net rotation over whole cycles |theta(kT) - theta(0)|",
          "rad", math.nan, f"< {THETA_DRIFT_RAD:g} rad",
          lambda m: max(run["theta_drift_rad"] for run in m.values()),
          lambda drift: drift < THETA_DRIFT_RAD),
    Claim("asymmetric", "speed about 1-2 um/s", "mean speed", "um/s", math.nan,
          f"between {SPEED_RANGE_UM_PER_S[0]:g} and {SPEED_RANGE_UM_PER_S[1]:g} um/s",
          lambda m: m["asymmetric"]["mean_speed_m_per_s"] * 1e6,
          lambda v: SPEED_RANGE_UM_PER_S[0] <= v <= SPEED_RANGE_UM_PER_S[1]),
)
