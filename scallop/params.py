"""Run parameters: typed, frozen, validated, and convertible to and from plain dicts.

Every quantity is SI and its unit is in its name (``mu0_Pa_s``, ``period_s``). Each section
checks its own invariants when it is built, so an invalid value is reported with the field's
full dotted name before any computation starts. The defaults are the paper's case
(docs/physics.md).
"""

from __future__ import annotations

import dataclasses
import json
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


def _numbers(section: str, name: str, value: Any) -> float | tuple[float, ...] | None:
    """None, a number, or a list of numbers (as a tuple), each finite."""
    if value is None:
        return None
    if isinstance(value, (list, tuple)):
        if not value:
            raise ParameterError(f"{section}.{name}", value, "must not be an empty list")
        return tuple(_number(section, name, v) for v in value)
    return _number(section, name, value)


def _rows(section: str, name: str, value: Any) -> tuple[tuple[float, ...], ...] | None:
    """None or a list of lists of numbers (a matrix, as nested tuples)."""
    if value is None:
        return None
    if not isinstance(value, (list, tuple)) or not value or not all(
            isinstance(row, (list, tuple)) and row for row in value):
        raise ParameterError(f"{section}.{name}", value, "must be a list of non-empty lists")
    rows = tuple(tuple(_number(section, name, v) for v in row) for row in value)
    if len({len(row) for row in rows}) > 1:
        raise ParameterError(f"{section}.{name}", value, "rows must have equal lengths")
    return rows


def _optional_number(section: str, name: str, value: Any) -> float | None:
    return None if value is None else _number(section, name, value)


def _text(section: str, name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise ParameterError(f"{section}.{name}", value, "must be a string")
    return value


def per_link(value: float | tuple[float, ...], count: int, key: str) -> tuple[float, ...]:
    """``value`` (one number for all, or a list of ``count``) as ``count`` numbers."""
    if isinstance(value, tuple):
        if len(value) != count:
            raise ParameterError(key, list(value), f"must list {count} values, one per "
                                 f"{'link' if key.startswith('geometry') else 'joint'}")
        return value
    return (value,) * count


def _integer(section: str, name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ParameterError(f"{section}.{name}", value, "must be an integer")
    return value



#: Field kind (a section's ``_NON_FLOAT`` value, 'float' by default) -> its coercion.
_COERCIONS = {"float": _number, "int": _integer, "numbers": _numbers, "rows": _rows,
              "optional": _optional_number, "str": _text}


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
            coerce = _COERCIONS.get(self._NON_FLOAT.get(f.name, "float"))
            if coerce is not None:  # other kinds (e.g. 'closing') are checked by the section
                value = coerce(self.SECTION, f.name, value)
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
        def plain(v):  # tuples back to lists, so YAML and JSON round-trip
            return [plain(x) for x in v] if isinstance(v, tuple) else v
        return {k: plain(v) for k, v in dataclasses.asdict(self).items()}


SHAPES = ("plate", "filament")


@dataclass(frozen=True)
class Geometry(_Section):
    """The chain of links (docs/chain.md). Two square plates by default: the keys ``*_1_*`` and
    ``*_2_*`` describe them, link 1 opening towards +alpha/2 and link 2 towards -alpha/2.

    For a chain of ``links`` > 2 (or to describe two links the same way), give the per-link
    lists ``length_m``, ``thickness_m``, ``mass_kg`` (and ``width_m``): one number for every
    link, or a list of ``links`` numbers; a list given replaces the numbered keys. Plates carry
    the RFT force per unit area times their width (square plates: width = length); filaments
    carry the force per unit length."""

    SECTION: ClassVar[str] = "geometry"
    _NON_FLOAT: ClassVar[dict[str, str]] = {
        "links": "int", "shape": "str", "length_m": "numbers", "width_m": "numbers",
        "thickness_m": "numbers", "mass_kg": "numbers",
    }
    length_1_m: float = 0.8e-3  #: side of square link 1 (length = width) [m]
    length_2_m: float = 0.8e-3  #: side of square link 2 [m]
    thickness_1_m: float = 0.1e-3  #: thickness of link 1 [m]; RFT radius a = thickness / 2
    thickness_2_m: float = 0.1e-3  #: thickness of link 2 [m]
    mass_1_kg: float = 61.76e-9  #: mass of link 1 [kg]
    mass_2_kg: float = 61.76e-9  #: mass of link 2 [kg]
    wave_number_per_m: float = 1.0  #: RFT sheet wave number k of the paper's Table I [1/m]
    links: int = 2  #: number of links N >= 2, joined in a line by N - 1 hinges
    shape: str = "plate"  #: 'plate' (force per area x width) or 'filament' (per length)
    length_m: float | tuple[float, ...] | None = None  #: per-link lengths [m]
    width_m: float | tuple[float, ...] | None = None  #: per-link plate widths [m]; None: square
    thickness_m: float | tuple[float, ...] | None = None  #: per-link thicknesses [m]
    mass_kg: float | tuple[float, ...] | None = None  #: per-link masses [kg]

    def _check(self) -> None:
        self._require("links", 2 <= self.links <= 64, "must lie in [2, 64]")
        self._require("shape", self.shape in SHAPES, f"must be one of {SHAPES}")
        for name in ("length_1_m", "length_2_m", "thickness_1_m", "thickness_2_m",
                     "mass_1_kg", "mass_2_kg", "wave_number_per_m"):
            self._require(name, getattr(self, name) > 0, "must be > 0")
        for name in ("length_m", "width_m", "thickness_m", "mass_kg"):
            value = getattr(self, name)
            if value is not None:
                values = per_link(value, self.links, f"geometry.{name}")
                self._require(name, min(values) > 0, "must be > 0")
        if self.links > 2:
            for name in ("length_m", "thickness_m", "mass_kg"):
                self._require(name, getattr(self, name) is not None,
                              f"is needed for a chain of {self.links} links (a number for "
                              "all links, or a list of one per link)")
        lengths, thicknesses = self.per_link("length"), self.per_link("thickness")
        for i, (length, thick) in enumerate(zip(lengths, thicknesses), start=1):
            if thick >= length:
                key = "thickness_m" if self.thickness_m is not None else f"thickness_{i}_m"
                raise ParameterError(
                    f"geometry.{key}", getattr(self, key),
                    f"link {i}: must be smaller than its length {length} m (slender-body drag "
                    "needs L > h)")

    def per_link(self, quantity: str) -> tuple[float, ...]:
        """One value per link of 'length', 'width', 'thickness' or 'mass' (SI)."""
        unit = "kg" if quantity == "mass" else "m"
        listed = getattr(self, f"{quantity}_{unit}")
        if listed is not None:
            return per_link(listed, self.links, f"geometry.{quantity}_{unit}")
        if quantity == "width":
            return self.per_link("length")  # square plates
        return tuple(getattr(self, f"{quantity}_{i}_{unit}") for i in (1, 2))

    @property
    def joints(self) -> int:
        return self.links - 1


LAWS = ("newtonian", "carreau", "carreau_yasuda", "cross", "power_law")


@dataclass(frozen=True)
class Fluid(_Section):
    """A generalised Newtonian fluid (docs/chain.md, fluid laws); the paper's Carreau fluid
    mu(g) = mu_inf + (mu0 - mu_inf) (1 + (lambda g)^2)^((n-1)/2) by default.

    The Newtonian drag coefficients come from the links' slenderness, or are given with both
    ``b_par_Pa_s`` and ``b_perp_Pa_s`` (e.g. a ratio b_perp / b_par = 2)."""

    SECTION: ClassVar[str] = "fluid"
    _NON_FLOAT: ClassVar[dict[str, str]] = {
        "law": "str", "b_par_Pa_s": "optional", "b_perp_Pa_s": "optional"}
    mu0_Pa_s: float = 0.377  #: zero-shear viscosity [Pa s]
    n: float = 0.3  #: power index [dimensionless], in (0, 2]: < 1 thins, 1 Newtonian, > 1 thickens
    lambda_s: float = 0.512  #: time constant [s]; 0 gives the Newtonian fluid
    mu_inf_Pa_s: float = 0.0  #: infinite-shear viscosity [Pa s], in [0, mu0)
    law: str = "carreau"  #: one of LAWS
    yasuda_a: float = 2.0  #: Carreau-Yasuda transition parameter a [dimensionless], > 0
    b_par_Pa_s: float | None = None  #: given RFT drag coefficient along a link [Pa s]
    b_perp_Pa_s: float | None = None  #: given RFT drag coefficient across a link [Pa s]

    def _check(self) -> None:
        self._require("law", self.law in LAWS, f"must be one of {LAWS}")
        self._require("mu0_Pa_s", self.mu0_Pa_s > 0, "must be > 0")
        self._require("n", 0 < self.n <= N_MAX, f"must lie in (0, {N_MAX:g}] (< 1 shear-thinning, "
                      "1 Newtonian, > 1 shear-thickening)")
        self._require("lambda_s", self.lambda_s >= 0, "must be >= 0")
        self._require(
            "mu_inf_Pa_s",
            0 <= self.mu_inf_Pa_s < self.mu0_Pa_s,
            f"must lie in [0, mu0_Pa_s) = [0, {self.mu0_Pa_s})",
        )
        self._require("yasuda_a", self.yasuda_a > 0, "must be > 0")
        if self.law == "cross":
            self._require("n", self.n < 1, "must be < 1 for the Cross law (exponent 1 - n > 0)")
        if self.law == "power_law":
            self._require("mu_inf_Pa_s", self.mu_inf_Pa_s == 0,
                          "must be 0 for the power law (it has no plateau)")
            self._require("lambda_s", self.lambda_s > 0,
                          "must be > 0 for the power law: 1 / lambda is its regularising rate")
        given = (self.b_par_Pa_s is not None, self.b_perp_Pa_s is not None)
        if any(given):
            missing = "b_par_Pa_s" if not given[0] else "b_perp_Pa_s"
            self._require(missing, all(given), "give both b_par_Pa_s and b_perp_Pa_s, or neither")
            self._require("b_par_Pa_s", self.b_par_Pa_s > 0, "must be > 0")
            self._require("b_perp_Pa_s", self.b_perp_Pa_s > 0, "must be > 0")

    @property
    def is_newtonian(self) -> bool:
        return self.law == "newtonian" or self.n == 1.0 or self.lambda_s == 0.0

    @property
    def effective_law(self) -> str:
        """The law the model evaluates: 'newtonian' whenever R = 1 identically."""
        return "newtonian" if self.is_newtonian else self.law

    @property
    def given_drag(self) -> tuple[float, float] | None:
        if self.b_par_Pa_s is None:
            return None
        return (self.b_par_Pa_s, self.b_perp_Pa_s)


CLOSING_RULES = ("balanced", "zero_mean")


def _set_closing(drive) -> None:
    """Check a torque drive's ``tau_close_N_m``: a rule of CLOSING_RULES or a number >= 0."""
    value = drive.tau_close_N_m
    if isinstance(value, str):
        if value not in CLOSING_RULES:
            raise ParameterError("drive.tau_close_N_m", value,
                                 f"must be a number [N m] or one of {CLOSING_RULES}")
    else:
        value = _number("drive", "tau_close_N_m", value)
        if value < 0:
            raise ParameterError("drive.tau_close_N_m", value, "must be >= 0 (its magnitude)")
        object.__setattr__(drive, "tau_close_N_m", value)


@dataclass(frozen=True)
class TorqueDrive(_Section):
    """The paper's square-wave torque at every joint: +tau_open for the first fraction d of
    each period, then -tau_close, joint j's wave delayed by ``phase`` j of a period. A positive
    torque opens the joint. ``tau_close_N_m`` is 'balanced' (periodic gait, found by a root
    solve; two links only), 'zero_mean' (tau_open d / (1 - d)) or a number [N m].
    ``opening_fraction``, ``tau_open_N_m`` and ``phase`` are one number for every joint or a
    list of one per joint."""

    SECTION: ClassVar[str] = "drive"
    _NON_FLOAT: ClassVar[dict[str, str]] = {
        "tau_close_N_m": "closing", "opening_fraction": "numbers", "tau_open_N_m": "numbers",
        "phase": "numbers"}
    kind: str = "torque"
    period_s: float = 4.0  #: actuation period T [s]
    opening_fraction: float | tuple[float, ...] = 0.5  #: fraction d of each period opening, (0, 1)
    tau_open_N_m: float | tuple[float, ...] = 2.5e-14  #: opening torque amplitude [N m]
    tau_close_N_m: str | float = "balanced"  #: closing amplitude [N m] or a rule
    phase: float | tuple[float, ...] = 0.0  #: delay of each joint's wave [fraction of a period]

    def __post_init__(self) -> None:
        _set_closing(self)
        super().__post_init__()

    def _check(self) -> None:
        self._require("period_s", self.period_s > 0, "must be > 0")
        d = _as_tuple(self.opening_fraction)
        self._require("opening_fraction", all(0 < v < 1 for v in d), "must lie in (0, 1)")
        self._require("tau_open_N_m", min(_as_tuple(self.tau_open_N_m)) > 0, "must be > 0")
        self._require("phase", all(0 <= v < 1 for v in _as_tuple(self.phase)),
                      "must lie in [0, 1) (a fraction of the period)")

    def per_joint(self, name: str, joints: int) -> tuple[float, ...]:
        """'opening_fraction', 'tau_open_N_m' or 'phase' as one value per joint."""
        return per_link(getattr(self, name), joints, f"drive.{name}")

    def zero_mean_tau_close_N_m(self, joints: int = 1) -> float | tuple[float, ...]:
        """tau_open d / (1 - d): one number for a single joint, else one per joint."""
        values = tuple(tau * d / (1.0 - d) for tau, d in zip(
            self.per_joint("tau_open_N_m", joints), self.per_joint("opening_fraction", joints)))
        return values[0] if joints == 1 else values



#: Largest switch width of the smooth torque wave, as a fraction of the period: the wave
#: sums three periodic images of each tanh edge, which is exact to 2 exp(-2 / w) (4e-9 at
#: 0.1) of the amplitude.
SMOOTHING_MAX = 0.1


@dataclass(frozen=True)
class SmoothTorqueDrive(_Section):
    """A smooth torque at every joint: the square wave's +tau_open while opening and
    -tau_close while closing, each switch a tanh edge of width ``smoothing_fraction`` of the
    period (the opening centred on [0, d T]), plus two Fourier modes:
    tau(t) = tau_open S(t) - tau_close (1 - S(t)) + sum_k [cos_k cos(k w t) + sin_k sin(k w t)],
    w = 2 pi / T, S(t) = sum_m (tanh((t / T + m) / s) - tanh((t / T + m - d) / s)) / 2 over
    the images m = -1, 0, 1. ``tau_close_N_m`` is 'balanced' (periodic gait; two links),
    'zero_mean' (tau_open d / (1 - d)) or a number [N m]. The same torque at every joint."""

    SECTION: ClassVar[str] = "drive"
    _NON_FLOAT: ClassVar[dict[str, str]] = {"tau_close_N_m": "closing"}
    kind: str = "smooth_torque"
    period_s: float = 4.0  #: actuation period T [s]
    opening_fraction: float = 0.5  #: fraction d of each period opening, in (0, 1)
    tau_open_N_m: float = 2.5e-14  #: opening torque amplitude [N m]
    tau_close_N_m: str | float = "balanced"  #: closing amplitude [N m] or a rule
    smoothing_fraction: float = 0.02  #: width s of each tanh edge [fraction of the period]
    cos_1_N_m: float = 0.0  #: first harmonic, cosine [N m]
    sin_1_N_m: float = 0.0  #: first harmonic, sine [N m]
    cos_2_N_m: float = 0.0  #: second harmonic, cosine [N m]
    sin_2_N_m: float = 0.0  #: second harmonic, sine [N m]

    def __post_init__(self) -> None:
        _set_closing(self)
        super().__post_init__()

    def _check(self) -> None:
        self._require("period_s", self.period_s > 0, "must be > 0")
        self._require("opening_fraction", 0 < self.opening_fraction < 1, "must lie in (0, 1)")
        self._require("tau_open_N_m", self.tau_open_N_m > 0, "must be > 0")
        self._require("smoothing_fraction", 0 < self.smoothing_fraction <= SMOOTHING_MAX,
                      f"must lie in (0, {SMOOTHING_MAX}] (a fraction of the period)")

    def harmonics(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(cosine, sine) amplitudes of harmonics 1, 2 [N m]."""
        return (self.cos_1_N_m, self.cos_2_N_m), (self.sin_1_N_m, self.sin_2_N_m)

    def zero_mean_tau_close_N_m(self, joints: int = 1) -> float | tuple[float, ...]:
        """tau_open d / (1 - d): the harmonics have zero mean, and S has mean d."""
        value = self.tau_open_N_m * self.opening_fraction / (1.0 - self.opening_fraction)
        return value if joints == 1 else (value,) * joints


def _as_tuple(value) -> tuple:
    return value if isinstance(value, tuple) else (value,)


@dataclass(frozen=True)
class PrescribedDrive(_Section):
    """Imposed reciprocal gait of two links: alpha rises from alpha_min to alpha_max during the
    first fraction of each period and falls back during the rest, each stroke a quintic
    smoothstep (zero rate and acceleration at both ends, so the gait is C2). The torque is
    reported."""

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

    def vertices(self, joints: int) -> tuple[tuple[float, ...], ...]:
        return ((self.alpha_min_rad,), (self.alpha_max_rad,))

    def side_ends(self) -> tuple[float, ...]:
        return (self.opening_fraction, 1.0)


TIMINGS = ("smoothstep", "linear")


@dataclass(frozen=True)
class PolygonGait(_Section):
    """Imposed joint angles going round a closed polygon in shape space, one side after the
    other. Each side is traversed with a quintic smoothstep in time ('smoothstep': the corners
    are smoothed in time, the shape stops at each vertex, so the gait is C2 and suits inertial
    runs) or at constant rate ('linear', the stroke of geometric-mechanics codes). Without
    ``vertices_rad``: a square of half-side ``amplitude_rad`` about ``centre_rad`` in joints 1
    and 2 (corners centre + a (-1, -1), (-1, +1), (+1, +1), (+1, -1), starting at the first:
    Purcell's stroke), further joints held at the centre."""

    SECTION: ClassVar[str] = "drive"
    _NON_FLOAT: ClassVar[dict[str, str]] = {
        "vertices_rad": "rows", "side_fractions": "numbers", "timing": "str"}
    kind: str = "polygon"
    period_s: float = 1.0  #: time once round the polygon [s]
    amplitude_rad: float = math.pi / 4  #: half-side a of the default square [rad]
    centre_rad: float = math.pi  #: centre of the default square [rad]; pi is straight
    vertices_rad: tuple[tuple[float, ...], ...] | None = None  #: P vertices x joints [rad]
    side_fractions: float | tuple[float, ...] | None = None  #: share of the period per side
    timing: str = "smoothstep"  #: 'smoothstep' or 'linear'

    def _check(self) -> None:
        self._require("period_s", self.period_s > 0, "must be > 0")
        self._require("amplitude_rad", self.amplitude_rad >= 0, "must be >= 0")
        self._require("timing", self.timing in TIMINGS, f"must be one of {TIMINGS}")
        if self.vertices_rad is not None:
            self._require("vertices_rad", len(self.vertices_rad) >= 2, "needs at least 2 vertices")
        if self.side_fractions is not None:
            fractions = _as_tuple(self.side_fractions)
            self._require("side_fractions", min(fractions) > 0, "must be > 0")
            self._require("side_fractions", len(fractions) == len(self.vertices(None)),
                          "needs one share per side (per vertex)")

    def vertices(self, joints: int | None) -> tuple[tuple[float, ...], ...]:
        if self.vertices_rad is not None:
            return self.vertices_rad
        c, a = self.centre_rad, self.amplitude_rad
        rest = (c,) * max(0, (joints or 2) - 2)
        return tuple((c + a * u, c + a * v) + rest
                     for u, v in ((-1, -1), (-1, 1), (1, 1), (1, -1)))

    def side_ends(self) -> tuple[float, ...]:
        """Ends of the sides as fractions of the period, the last 1."""
        count = len(self.vertices(None))
        shares = _as_tuple(self.side_fractions) if self.side_fractions else (1.0,) * count
        total = sum(shares)
        ends = [sum(shares[: i + 1]) / total for i in range(count)]
        ends[-1] = 1.0
        return tuple(ends)


@dataclass(frozen=True)
class FourierGait(_Section):
    """Imposed joint angles as Fourier series in time, the form geometric-mechanics codes store
    gaits in: alpha_j(t) = mean_j + sum_k [cos_jk cos(k w t) + sin_jk sin(k w t)], w = 2 pi / T.
    Without coefficients: a circle of radius ``amplitude_rad`` about ``centre_rad`` in joints 1
    and 2 (alpha_1 = c - a cos w t, alpha_2 = c - a sin w t), further joints at the centre; or,
    with ``phase_lag``, a travelling wave defined for any number of joints, each joint lagging
    the one before by ``phase_lag`` of a period: alpha_j = c - a cos(w t - 2 pi (j - 1) lag)
    (lag 1/4 with two joints is the circle; one joint flaps reciprocally)."""

    SECTION: ClassVar[str] = "drive"
    _NON_FLOAT: ClassVar[dict[str, str]] = {
        "mean_rad": "numbers", "cos_rad": "rows", "sin_rad": "rows", "phase_lag": "optional"}
    kind: str = "fourier"
    period_s: float = 1.0  #: gait period T [s]
    amplitude_rad: float = math.pi / 4  #: radius of the default circle [rad]
    centre_rad: float = math.pi  #: centre of the default circle [rad]
    mean_rad: float | tuple[float, ...] | None = None  #: mean angle per joint [rad]
    cos_rad: tuple[tuple[float, ...], ...] | None = None  #: joints x harmonics [rad]
    sin_rad: tuple[tuple[float, ...], ...] | None = None  #: joints x harmonics [rad]
    #: delay of each joint's wave behind the one before [fraction of a period], in [0, 1)
    phase_lag: float | None = None

    def _check(self) -> None:
        self._require("period_s", self.period_s > 0, "must be > 0")
        self._require("amplitude_rad", self.amplitude_rad >= 0, "must be >= 0")
        if self.phase_lag is not None:
            self._require("phase_lag", 0 <= self.phase_lag < 1,
                          "must lie in [0, 1) (a fraction of the period)")
            self._require("phase_lag", self.cos_rad is None,
                          "give phase_lag (a travelling wave) or cos_rad and sin_rad, not both")
        if (self.cos_rad is None) != (self.sin_rad is None):
            self._require("sin_rad" if self.sin_rad is None else "cos_rad", False,
                          "give both cos_rad and sin_rad, or neither")
        if self.cos_rad is not None:
            self._require("sin_rad", len(self.sin_rad) == len(self.cos_rad)
                          and len(self.sin_rad[0]) == len(self.cos_rad[0]),
                          "must have the shape of cos_rad (joints x harmonics)")

    def coefficients(self, joints: int):
        """(mean (J,), cos (J, K), sin (J, K)) [rad]."""
        if self.phase_lag is not None:  # c - a cos(w t - p_j) = c - a (cos p_j cos + sin p_j sin)
            lags = [TWO_PI * j * self.phase_lag for j in range(joints)]
            cos = [[-self.amplitude_rad * math.cos(p)] for p in lags]
            sin = [[-self.amplitude_rad * math.sin(p)] for p in lags]
        elif self.cos_rad is None:
            cos = [[-self.amplitude_rad], [0.0]] + [[0.0]] * (joints - 2)
            sin = [[0.0], [-self.amplitude_rad]] + [[0.0]] * (joints - 2)
        else:
            cos, sin = [list(r) for r in self.cos_rad], [list(r) for r in self.sin_rad]
        mean = self.mean_rad if self.mean_rad is not None else self.centre_rad
        return per_link(mean, joints, "drive.mean_rad"), cos, sin


DRIVES = {"torque": TorqueDrive, "smooth_torque": SmoothTorqueDrive,
          "prescribed": PrescribedDrive, "polygon": PolygonGait, "fourier": FourierGait}
Drive = TorqueDrive | SmoothTorqueDrive | PrescribedDrive | PolygonGait | FourierGait
#: The drives that impose joint torques (and so have a closing rule).
TORQUE_DRIVES = (TorqueDrive, SmoothTorqueDrive)
GAITS = (PrescribedDrive, PolygonGait, FourierGait)


@dataclass(frozen=True)
class Initial(_Section):
    """Initial configuration; the swimmer starts at rest. An imposed gait sets the joint
    angles itself (its shape at t = 0)."""

    SECTION: ClassVar[str] = "initial"
    _NON_FLOAT: ClassVar[dict[str, str]] = {"joint_angles_rad": "numbers"}
    x_m: float = 0.0  #: base joint x [m] (the hinge of two links)
    y_m: float = 0.0  #: base joint y [m]
    theta_rad: float = 0.523  #: body axis (bisector at the base joint) against the lab x axis
    alpha_rad: float = 0.5618  #: opening angle [rad], in (0, 2 pi); prescribed drives use alpha_min
    #: opening angle of each joint [rad] (one number for all, or one per joint); default alpha_rad
    joint_angles_rad: float | tuple[float, ...] | None = None

    def _check(self) -> None:
        for name in ("x_m", "y_m"):
            self._require(name, abs(getattr(self, name)) <= POSITION_MAX_M,
                          f"must lie in [-{POSITION_MAX_M:g}, {POSITION_MAX_M:g}] m")
        self._require("theta_rad", abs(self.theta_rad) <= ANGLE_MAX_RAD,
                      f"must lie in [-{ANGLE_MAX_RAD:g}, {ANGLE_MAX_RAD:g}] rad")
        self._require("alpha_rad", 0 < self.alpha_rad < TWO_PI, "must lie in (0, 2 pi)")
        if self.joint_angles_rad is not None:
            self._require("joint_angles_rad",
                          all(0 < v < TWO_PI for v in _as_tuple(self.joint_angles_rad)),
                          "must lie in (0, 2 pi)")

    def joint_angles(self, joints: int) -> tuple[float, ...]:
        if self.joint_angles_rad is None:
            return (self.alpha_rad,) * joints
        return per_link(self.joint_angles_rad, joints, "initial.joint_angles_rad")


METHODS = ("dopri8", "tsit5", "kvaerno5")
DYNAMICS = ("inertial", "overdamped")


@dataclass(frozen=True)
class Solver(_Section):
    """Integration and output settings."""

    SECTION: ClassVar[str] = "solver"
    _NON_FLOAT: ClassVar[dict[str, str]] = {
        "quadrature_nodes": "int",
        "max_steps": "int",
        "settle_cycles": "int",
        "method": "str",
        "dynamics": "str",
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
    #: 'inertial' (Lagrangian dynamics) or 'overdamped' (no inertia: force and torque balance)
    dynamics: str = "inertial"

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
        self._require("dynamics", self.dynamics in DYNAMICS, f"must be one of {DYNAMICS}")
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
        """Checks across sections: the drive and the initial state against the chain."""
        # Each period costs two stroke switches the solver must step onto, a saved state and
        # the samples of the metrics: bound their count before any array is sized by it.
        periods = self.solver.t_end_s / self.drive.period_s
        if periods > MAX_PERIODS:
            raise ParameterError(
                "drive.period_s", self.drive.period_s,
                f"gives {periods:.3g} periods (2 stroke switches each) in solver.t_end_s = "
                f"{self.solver.t_end_s} s; at most {MAX_PERIODS} (raise the period or shorten "
                "t_end_s)")
        joints, drive = self.geometry.joints, self.drive
        self.initial.joint_angles(joints)
        if isinstance(drive, TORQUE_DRIVES):
            if isinstance(drive, TorqueDrive):
                for name in ("opening_fraction", "tau_open_N_m", "phase"):
                    drive.per_joint(name, joints)
            if drive.tau_close_N_m == "balanced" and joints > 1:
                raise ParameterError("drive.tau_close_N_m", "balanced", "the balanced closing "
                                     "rule needs two links; give a number or 'zero_mean'")
            return
        if isinstance(drive, PrescribedDrive) and joints > 1:
            raise ParameterError("drive.kind", "prescribed", "is the two-link gait; for "
                                 f"{self.geometry.links} links use 'polygon' or 'fourier'")
        start, key = gait_start(drive, joints)
        for j, angle in enumerate(start, start=1):
            if not 0 < angle < TWO_PI:
                raise ParameterError(key, getattr(drive, key.partition(".")[2]),
                                     f"folds joint {j} through its neighbour at t = 0 "
                                     f"(angle {angle:.6g} rad, must lie in (0, 2 pi))")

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


def gait_start(drive, joints: int) -> tuple[tuple[float, ...], str]:
    """The joint angles of an imposed gait at t = 0 [rad], and the key that sets them; checks
    that the gait has one angle per joint."""
    if isinstance(drive, FourierGait):
        mean, cos, sin = drive.coefficients(joints)
        for key, rows in (("drive.cos_rad", cos), ("drive.sin_rad", sin)):
            if len(rows) != joints:
                raise ParameterError(key, rows, f"needs {joints} rows, one per joint")
        key = ("drive.mean_rad" if drive.mean_rad is not None else "drive.centre_rad"
               if drive.cos_rad is not None else "drive.amplitude_rad")
        return tuple(m + sum(c) for m, c in zip(mean, cos)), key
    vertices = drive.vertices(joints)
    key = ("drive.vertices_rad" if getattr(drive, "vertices_rad", None) is not None
           else "drive.alpha_min_rad" if isinstance(drive, PrescribedDrive)
           else "drive.amplitude_rad")
    if any(len(v) != joints for v in vertices):
        raise ParameterError(key, [list(v) for v in vertices],
                             f"each vertex needs {joints} angles, one per joint")
    return vertices[0], key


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
    """``'fluid.n=0.2'`` -> ``('fluid.n', 0.2)``; a value in brackets is a list of numbers
    (``'geometry.length_m=[1e-3, 2e-3, 1e-3]'``, nested for a matrix), read as JSON."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ParameterError(text, text, "expected key=value, e.g. fluid.n=0.2")
    key, value = key.strip(), value.strip()
    if not value.startswith("["):
        return key, parse_value(value)
    try:
        listed = json.loads(value)
    except ValueError:
        listed = None
    if not _number_list(listed):
        raise ParameterError(key, value, "a list must be numbers in brackets, e.g. "
                             "[1e-3, 2e-3, 1e-3] (a matrix: [[1, 2], [3, 4]])")
    return key, listed


def _number_list(value: Any) -> bool:
    """A non-empty list of numbers, or of such lists."""
    if isinstance(value, list):
        return bool(value) and all(_number_list(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)
