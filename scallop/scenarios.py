"""Named scenarios: the paper's five (section V.A), as changes to its base case, and chain
scenarios beyond the paper (Purcell's three-link swimmer), as changes to their own base."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .params import ParameterError, RunParams

#: name -> (dotted overrides of the base case, the paper's words)
SCENARIOS: dict[str, tuple[dict[str, Any], str]] = {
    "symmetric": ({"drive.opening_fraction": 0.5}, "negligible net displacement"),
    "asymmetric": ({"drive.opening_fraction": 0.75}, "net displacement"),
    "high_mu0": (
        {"drive.opening_fraction": 0.75, "fluid.mu0_Pa_s": 0.6},
        "decreases to around 60 um in 100 s",
    ),
    "low_n": (
        {"drive.opening_fraction": 0.75, "fluid.n": 0.2},
        "increases to around 200 um in 100 s",
    ),
    "long_period": (
        {"drive.opening_fraction": 0.75, "drive.period_s": 6.0},
        "greater displacement than T = 4 s",
    ),
}

#: Fluid label -> dotted overrides of the base parameters, for the analyses that compare the
#: paper's fluid with the Newtonian one (accessibility, optimisation): 'carreau' is the base
#: fluid (the paper's); 'newtonian' keeps mu0 and sets n = 1, so R = 1 everywhere.
FLUIDS: dict[str, dict[str, float]] = {"carreau": {}, "newtonian": {"fluid.n": 1.0}}


#: Purcell's three-link swimmer as geometric-mechanics codes model it: three equal slender
#: links of 1 mm (total length 3 mm, the size of a small crustacean's appendage), Newtonian,
#: drag given with the ratio b_perp / b_par = 2 (b_par = 1 mPa s, water-like), no inertia.
#: The displacement per cycle in body lengths depends on none of the numbers but the ratio.
#: The solver's default settling rule applies (the first solver.settle_cycles = 2 cycles are
#: transient): an overdamped imposed gait repeats its motion from its first cycle, so it loses
#: nothing but two cycles of the mean, while a chain with inertia or driven by torques starts
#: at rest and settles.
PURCELL_BASE: dict[str, dict[str, Any]] = {
    "geometry": {"links": 3, "shape": "filament", "length_m": 1e-3, "thickness_m": 2e-5,
                 "mass_kg": 1e-9},
    "fluid": {"law": "newtonian", "mu0_Pa_s": 1e-3, "n": 1.0, "lambda_s": 0.0,
              "b_par_Pa_s": 1e-3, "b_perp_Pa_s": 2e-3},
    "drive": {"kind": "polygon"},  # purcell_square sets its timing: other kinds have none
    "initial": {"theta_rad": 0.0},
    "solver": {"dynamics": "overdamped", "t_end_s": 10.0, "output_rate_Hz": 100.0},
}

#: name -> (dotted overrides of the Purcell base, what it shows)
CHAIN_SCENARIOS: dict[str, tuple[dict[str, Any], str]] = {
    "purcell_square": (
        {"drive.kind": "polygon", "drive.period_s": 1.0, "drive.amplitude_rad": 1.0471975511965976,
         "drive.timing": "linear"},
        "Purcell's square stroke of half-side pi/3: net swimming along the middle link",
    ),
    "purcell_circle": (
        {"drive.kind": "fourier", "drive.period_s": 1.0, "drive.amplitude_rad": 1.0},
        "a circular stroke of radius 1 rad in shape space",
    ),
    # Defined for any geometry.links (the links are equal, set by one number each): every
    # joint a quarter period behind the one before. Three links give purcell_circle's circle;
    # two links flap reciprocally and, Newtonian and overdamped, do not swim.
    "travelling_wave": (
        {"drive.kind": "fourier", "drive.period_s": 1.0, "drive.amplitude_rad": 1.0,
         "drive.phase_lag": 0.25},
        "a travelling wave of joint angles, a quarter period from joint to joint, any N",
    ),
}

#: The key of a workflow config's scenario that names a package scenario to start from
#: (``{from: purcell_square, drive.amplitude_rad: 0.5}``): its own base, not the config's.
FROM_KEY = "from"


def scenario_params(name: str, overrides: Mapping[str, Any] | None = None,
                    base: RunParams | None = None,
                    scenarios: Mapping[str, Mapping[str, Any]] | None = None) -> RunParams:
    """The named scenario on ``base``, then ``overrides``.

    ``scenarios`` maps names to dotted overrides of the base, as a workflow config declares
    them; an entry with the key ``from`` (``FROM_KEY``) starts instead from that package
    scenario, on its own base, and ``base`` does not apply to it. By default the paper's five
    (``SCENARIOS``, on the paper's base case) and the chain scenarios (``CHAIN_SCENARIOS``, on
    the Purcell swimmer's base, ``PURCELL_BASE``)."""
    if scenarios is not None:
        if name not in scenarios:
            raise ParameterError("scenario", name,
                                 f"unknown scenario; known: {sorted(scenarios)}")
        changes = dict(scenarios[name] or {})
        origin = changes.pop(FROM_KEY, None)
        if origin is None:
            return _changed(base or RunParams(), changes, overrides)
        if not isinstance(origin, str) or origin not in {*SCENARIOS, *CHAIN_SCENARIOS}:
            raise ParameterError(FROM_KEY, origin, "names no package scenario; known: "
                                 f"{sorted({*SCENARIOS, *CHAIN_SCENARIOS})}")
        return scenario_params(origin).with_overrides({**changes, **dict(overrides or {})})
    if name in CHAIN_SCENARIOS:
        return _changed(base or RunParams.from_dict(PURCELL_BASE), CHAIN_SCENARIOS[name][0],
                        overrides)
    if name not in SCENARIOS:
        known = sorted({*SCENARIOS, *CHAIN_SCENARIOS})
        raise ParameterError("scenario", name, f"unknown scenario; known: {known}")
    return _changed(base or RunParams(), SCENARIOS[name][0], overrides)


def _changed(base: RunParams, changes: Mapping[str, Any],
             overrides: Mapping[str, Any] | None) -> RunParams:
    """``base`` with the scenario's ``changes``, then ``overrides`` on top: two changes, so
    that an override replaces what the scenario set (a polygon's vertices its square's size)."""
    params = base.with_overrides(changes)
    return params.with_overrides(overrides) if overrides else params
