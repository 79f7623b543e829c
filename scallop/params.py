"""Run parameters: typed, frozen, validated, and convertible to and from plain dicts.

Every quantity is SI and its unit is in its name (``mu0_Pa_s``, ``period_s``). Each section
checks its own invariants when it is built, so an invalid value is reported with the field's
full dotted name before any computation starts. The defaults are the paper's case
(docs/physics.md).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

TWO_PI = 2.0 * math.pi

#: Limits on what one run may ask for, so that a typo fails at once instead of after minutes
#: or with an out-of-memory error. A 100 s run of the paper has 25 periods and 2001 rows.
MAX_PERIODS = 10_000  #: periods per run: 2 stroke switches and a saved state each
MAX_OUTPUT_ROWS = 1_000_000  #: output rows per run (17 float64 columns: about 140 MB)
MAX_STEPS_LIMIT = 1_000_000_000  #: solver.max_steps above this is a typo (days of computing)
#: Carreau power index range: n < 1 thins, n = 1 is Newtonian, 1 < n <= 2 thickens (the
#: viscosity then grows like (lambda g)^(n - 1), at most linearly in the shear rate).
N_MAX = 2.0
#: Largest initial |x|, |y| [m] and |theta| [rad]: 1 m is 1250 link lengths. Far out, the
#: swimmer's micron-sized displacement drowns in the rounding of its position (x_m = 1e300
#: ran to a wrong result without any error).
POSITION_MAX_M, ANGLE_MAX_RAD = 1.0, 1e3


class ParameterError(ValueError):
    """An invalid parameter: names the dotted field, the offending value and what is allowed."""

    def __init__(self, name: str, value: Any, reason: str):
        self.name = name
        self.value = value
        super().__init__(f"{name} = {value!r}: {reason}")


def _number(section: str, name: str, value: Any) -> float:
    """``value`` as a finite float, or a ParameterError naming ``section.name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{section}.{name}", value, "must be a number")
    if not math.isfinite(value):
        raise ParameterError(f"{section}.{name}", value, "must be finite")
    return float(value)


def _integer(section: str, name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ParameterError(f"{section}.{name}", value, "must be an integer")
    return value


class _Section:
    """Shared machinery for a parameter section: coercion, checks and dict conversion."""

    SECTION: ClassVar[str] = ""
    # Fields that are not plain floats: name -> coercion function.
    _NON_FLOAT: ClassVar[dict[str, str]] = {}

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "kind":
                if value != f.default:
                    raise ParameterError(f"{self.SECTION}.kind", value, f"must be {f.default!r}")
                continue
            kind = self._NON_FLOAT.get(f.name, "float")
            if kind == "float":
                value = _number(self.SECTION, f.name, value)
            elif kind == "int":
                value = _integer(self.SECTION, f.name, value)
            object.__setattr__(self, f.name, value)
        self._check()

    def _check(self) -> None:  # pragma: no cover - overridden
        pass

    def _require(self, name: str, ok: bool, reason: str) -> None:
        if not ok:
            raise ParameterError(f"{self.SECTION}.{name}", getattr(self, name), reason)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None):
        data = dict(data or {})
        known = {f.name for f in dataclasses.fields(cls)}
        for key in data:
            if key not in known:
                raise ParameterError(
                    f"{cls.SECTION}.{key}", data[key], f"unknown key; known keys: {sorted(known)}"
                )
        return cls(**data)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Geometry(_Section):
    """The two square plates. Link 1 opens towards +alpha/2, link 2 towards -alpha/2."""

    SECTION: ClassVar[str] = "geometry"
    length_1_m: float = 0.8e-3  #: side of square link 1 (length = width) [m]
    length_2_m: float = 0.8e-3  #: side of square link 2 [m]
    thickness_1_m: float = 0.1e-3  #: thickness of link 1 [m]; RFT radius a = thickness / 2
    thickness_2_m: float = 0.1e-3  #: thickness of link 2 [m]
    mass_1_kg: float = 61.76e-9  #: mass of link 1 [kg]
    mass_2_kg: float = 61.76e-9  #: mass of link 2 [kg]
    wave_number_per_m: float = 1.0  #: RFT sheet wave number k of the paper's Table I [1/m]

    def _check(self) -> None:
        for name in (f.name for f in dataclasses.fields(self)):
            self._require(name, getattr(self, name) > 0, "must be > 0")
        for i in (1, 2):
            self._require(
                f"thickness_{i}_m",
                getattr(self, f"thickness_{i}_m") < getattr(self, f"length_{i}_m"),
                f"must be smaller than length_{i}_m (slender-body drag needs L > h)",
            )


@dataclass(frozen=True)
class Fluid(_Section):
    """Carreau fluid: mu(g) = mu_inf + (mu0 - mu_inf) (1 + (lambda g)^2)^((n-1)/2)."""

    SECTION: ClassVar[str] = "fluid"
    mu0_Pa_s: float = 0.377  #: zero-shear viscosity [Pa s]
    n: float = 0.3  #: power index [dimensionless], in (0, 2]: < 1 thins, 1 Newtonian, > 1 thickens
    lambda_s: float = 0.512  #: relaxation time [s]; 0 gives the Newtonian fluid
    mu_inf_Pa_s: float = 0.0  #: infinite-shear viscosity [Pa s], in [0, mu0)

    def _check(self) -> None:
        self._require("mu0_Pa_s", self.mu0_Pa_s > 0, "must be > 0")
        self._require("n", 0 < self.n <= N_MAX, f"must lie in (0, {N_MAX:g}] (< 1 shear-thinning, "
                      "1 Newtonian, > 1 shear-thickening)")
        self._require("lambda_s", self.lambda_s >= 0, "must be >= 0")
        self._require(
            "mu_inf_Pa_s",
            0 <= self.mu_inf_Pa_s < self.mu0_Pa_s,
            f"must lie in [0, mu0_Pa_s) = [0, {self.mu0_Pa_s})",
        )

    @property
    def is_newtonian(self) -> bool:
        return self.n == 1.0 or self.lambda_s == 0.0


CLOSING_RULES = ("balanced", "zero_mean")


@dataclass(frozen=True)
class TorqueDrive(_Section):
    """The paper's square-wave torque: +tau_open for the first fraction of each period, then
    -tau_close. ``tau_close_N_m`` is 'balanced' (periodic gait, found by a root solve),
    'zero_mean' (tau_open d / (1 - d)) or a number [N m]."""

    SECTION: ClassVar[str] = "drive"
    _NON_FLOAT: ClassVar[dict[str, str]] = {"tau_close_N_m": "closing"}
    kind: str = "torque"
    period_s: float = 4.0  #: actuation period T [s]
    opening_fraction: float = 0.5  #: fraction d of each period spent opening, in (0, 1)
    tau_open_N_m: float = 2.5e-14  #: opening torque amplitude [N m]
    tau_close_N_m: str | float = "balanced"  #: closing amplitude [N m] or a rule

    def __post_init__(self) -> None:
        value = self.tau_close_N_m
        if isinstance(value, str):
            if value not in CLOSING_RULES:
                raise ParameterError("drive.tau_close_N_m", value,
                                     f"must be a number [N m] or one of {CLOSING_RULES}")
        else:
            value = _number("drive", "tau_close_N_m", value)
            if value < 0:
                raise ParameterError("drive.tau_close_N_m", value, "must be >= 0 (its magnitude)")
            object.__setattr__(self, "tau_close_N_m", value)
        super().__post_init__()

    def _check(self) -> None:
        self._require("period_s", self.period_s > 0, "must be > 0")
        self._require("opening_fraction", 0 < self.opening_fraction < 1, "must lie in (0, 1)")
        self._require("tau_open_N_m", self.tau_open_N_m > 0, "must be > 0")

    def zero_mean_tau_close_N_m(self) -> float:
        d = self.opening_fraction
        return self.tau_open_N_m * d / (1.0 - d)


@dataclass(frozen=True)
class PrescribedDrive(_Section):
    """Imposed reciprocal gait: alpha rises from alpha_min to alpha_max during the first
    fraction of each period and falls back during the rest, each stroke a quintic smoothstep
    (zero rate and acceleration at both ends, so the gait is C2). The torque is reported."""

    SECTION: ClassVar[str] = "drive"
    kind: str = "prescribed"
    period_s: float = 4.0  #: gait period T [s]
    opening_fraction: float = 0.75  #: fraction d of each period spent opening, in (0, 1)
    alpha_min_rad: float = 0.5618  #: closed opening angle [rad]; also alpha(0)
    alpha_max_rad: float = 1.2  #: open opening angle [rad]

    def _check(self) -> None:
        self._require("period_s", self.period_s > 0, "must be > 0")
        self._require("opening_fraction", 0 < self.opening_fraction < 1, "must lie in (0, 1)")
        self._require("alpha_min_rad", 0 < self.alpha_min_rad < TWO_PI, "must lie in (0, 2 pi)")
        self._require(
            "alpha_max_rad",
            self.alpha_min_rad < self.alpha_max_rad < TWO_PI,
            f"must lie in (alpha_min_rad, 2 pi) = ({self.alpha_min_rad}, {TWO_PI:.6f})",
        )


DRIVES = {"torque": TorqueDrive, "prescribed": PrescribedDrive}
Drive = TorqueDrive | PrescribedDrive


@dataclass(frozen=True)
class Initial(_Section):
    """Initial configuration; the scallop starts at rest."""

    SECTION: ClassVar[str] = "initial"
    x_m: float = 0.0  #: hinge x [m]
    y_m: float = 0.0  #: hinge y [m]
    theta_rad: float = 0.523  #: body axis against the lab x axis [rad]
    alpha_rad: float = 0.5618  #: opening angle [rad], in (0, 2 pi); prescribed drives use alpha_min

    def _check(self) -> None:
        for name in ("x_m", "y_m"):
            self._require(name, abs(getattr(self, name)) <= POSITION_MAX_M,
                          f"must lie in [-{POSITION_MAX_M:g}, {POSITION_MAX_M:g}] m")
        self._require("theta_rad", abs(self.theta_rad) <= ANGLE_MAX_RAD,
                      f"must lie in [-{ANGLE_MAX_RAD:g}, {ANGLE_MAX_RAD:g}] rad")
        self._require("alpha_rad", 0 < self.alpha_rad < TWO_PI, "must lie in (0, 2 pi)")


METHODS = ("dopri8", "tsit5", "kvaerno5")


@dataclass(frozen=True)
class Solver(_Section):
    """Integration and output settings."""

    SECTION: ClassVar[str] = "solver"
    _NON_FLOAT: ClassVar[dict[str, str]] = {
        "quadrature_nodes": "int",
        "max_steps": "int",
        "settle_cycles": "int",
        "method": "str",
    }
    t_end_s: float = 100.0  #: simulated duration [s]
    output_rate_Hz: float = 20.0  #: rows per second of simulated time in the output [Hz]
    rtol: float = 1e-8  #: relative tolerance of the step-size controller
    atol: float = 1e-10  #: absolute tolerance on the state scaled by L, 1 rad and the drag energy
    quadrature_nodes: int = 16  #: Gauss-Legendre nodes along each link
    method: str = "dopri8"  #: 'dopri8' or 'tsit5' (explicit), 'kvaerno5' (implicit: tiny masses)
    max_steps: int = 1_000_000  #: step budget; exceeding it is an error, not a silent stop
    #: periods discarded as transient before per-cycle metrics; none if the run has no more
    #: whole periods than this (the metrics record how many were dropped: transient_cycles)
    settle_cycles: int = 2

    def _check(self) -> None:
        self._require("t_end_s", self.t_end_s > 0, "must be > 0")
        self._require("output_rate_Hz", self.output_rate_Hz > 0, "must be > 0")
        self._require("rtol", 0 < self.rtol < 1, "must lie in (0, 1)")
        self._require("atol", self.atol > 0, "must be > 0")
        self._require("quadrature_nodes", 2 <= self.quadrature_nodes <= 256, "must lie in [2, 256]")
        self._require("method", self.method in METHODS, f"must be one of {METHODS}")
        self._require("max_steps", 0 < self.max_steps <= MAX_STEPS_LIMIT,
                      f"must lie in [1, {MAX_STEPS_LIMIT:.0e}]")
        self._require("settle_cycles", self.settle_cycles >= 0, "must be >= 0")
        rows = self.t_end_s * self.output_rate_Hz
        self._require(
            "output_rate_Hz", rows <= MAX_OUTPUT_ROWS,
            f"gives {rows:.3g} output rows over solver.t_end_s = {self.t_end_s} s; at most "
            f"{MAX_OUTPUT_ROWS:.0e} (lower the rate or t_end_s)",
        )


@dataclass(frozen=True)
class RunParams:
    """Everything that defines one run."""

    geometry: Geometry = field(default_factory=Geometry)
    fluid: Fluid = field(default_factory=Fluid)
    drive: Drive = field(default_factory=TorqueDrive)
    initial: Initial = field(default_factory=Initial)
    solver: Solver = field(default_factory=Solver)

    SECTIONS: ClassVar[tuple[str, ...]] = ("geometry", "fluid", "drive", "initial", "solver")

    def __post_init__(self) -> None:
        # Each period costs two stroke switches the solver must step onto, a saved state and
        # the samples of the metrics: bound their count before any array is sized by it.
        periods = self.solver.t_end_s / self.drive.period_s
        if periods > MAX_PERIODS:
            raise ParameterError(
                "drive.period_s", self.drive.period_s,
                f"gives {periods:.3g} periods (2 stroke switches each) in solver.t_end_s = "
                f"{self.solver.t_end_s} s; at most {MAX_PERIODS} (raise the period or shorten "
                "t_end_s)")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> RunParams:
        data = dict(data or {})
        for key in data:
            if key not in cls.SECTIONS:
                raise ParameterError(key, data[key],
                                     f"unknown section; known: {list(cls.SECTIONS)}")
            if data[key] is not None and not isinstance(data[key], Mapping):
                raise ParameterError(key, data[key], "must be a mapping of parameters")
        drive = dict(data.get("drive") or {})
        kind = drive.get("kind", "torque")
        if kind not in DRIVES:
            raise ParameterError("drive.kind", kind, f"must be one of {sorted(DRIVES)}")
        return cls(
            geometry=Geometry.from_dict(data.get("geometry")),
            fluid=Fluid.from_dict(data.get("fluid")),
            drive=DRIVES[kind].from_dict(drive),
            initial=Initial.from_dict(data.get("initial")),
            solver=Solver.from_dict(data.get("solver")),
        )

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return {name: getattr(self, name).to_dict() for name in self.SECTIONS}

    @classmethod
    def from_yaml(cls, text: str) -> RunParams:
        from .yamlio import load_yaml

        return cls.from_dict(load_yaml(text))

    def to_yaml(self) -> str:
        import yaml

        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    def with_overrides(self, overrides: Mapping[str, Any]) -> RunParams:
        """A copy with dotted keys replaced, e.g. ``{"fluid.n": 0.2, "drive.period_s": 6}``.

        Changing ``drive.kind`` starts that drive from its own defaults, keeping only the keys
        set in the same call."""
        return RunParams.from_dict(apply_overrides(self.to_dict(), overrides))


def apply_overrides(tree: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Nested dict ``tree`` with dotted keys of ``overrides`` replaced (a new dict)."""
    out = {k: dict(v) if isinstance(v, Mapping) else v for k, v in tree.items()}
    new_kind = overrides.get("drive.kind")
    if new_kind is not None and new_kind != out.get("drive", {}).get("kind"):
        out["drive"] = {"kind": new_kind}
    for key, value in overrides.items():
        section, sep, name = key.partition(".")
        if not sep or not name or "." in name:
            raise ParameterError(key, value, "override keys are 'section.name', e.g. 'fluid.n'")
        if section not in RunParams.SECTIONS:
            raise ParameterError(key, value, f"unknown section; known: {list(RunParams.SECTIONS)}")
        out.setdefault(section, {})
        out[section][name] = value
    return out


def parse_value(text: str) -> Any:
    """A command-line value: an int, a float (``1e-14`` included), or the string itself."""
    for convert in (int, float):
        try:
            return convert(text)
        except ValueError:
            pass
    return text


def parse_assignment(text: str) -> tuple[str, Any]:
    """``'fluid.n=0.2'`` -> ``('fluid.n', 0.2)``."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ParameterError(text, text, "expected key=value, e.g. fluid.n=0.2")
    return key.strip(), parse_value(value.strip())
