"""Everything that defines one run: the sections together, and the checks across them."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from ..core.errors import ParameterError
from ..drives import DRIVES, Drive, TorqueDrive
from ..loads import LOADS, Load, NoField
from .fluid import Fluid
from .geometry import Geometry
from .initial import Initial
from .overrides import SECTIONS, apply_overrides
from .solver import Solver

#: Periods per run at most (2 stroke switches and a saved state each), so that a typo fails
#: at once instead of after minutes or with an out-of-memory error. A 100 s run of the paper
#: has 25 periods.
MAX_PERIODS = 10_000


@dataclass(frozen=True)
class RunParams:
    """Everything that defines one run."""

    geometry: Geometry = dataclasses.field(default_factory=Geometry)
    fluid: Fluid = dataclasses.field(default_factory=Fluid)
    drive: Drive = dataclasses.field(default_factory=TorqueDrive)
    field: Load = dataclasses.field(default_factory=NoField)  #: an external load (none)
    initial: Initial = dataclasses.field(default_factory=Initial)
    solver: Solver = dataclasses.field(default_factory=Solver)

    SECTIONS: ClassVar[tuple[str, ...]] = SECTIONS

    def __post_init__(self) -> None:
        """Checks across sections: the drive, the field, the wall and the initial state
        against the chain, and the run's period."""
        self.fluid.check_chain(self.geometry)
        self.field.check_chain(self.geometry)
        if self.period_s is None:
            raise ParameterError("drive.kind", self.drive.kind, "has no period of its own, and "
                                 f"field.kind = {self.field.kind!r} has none: give a periodic "
                                 "field")
        # Each period costs two stroke switches the solver must step onto, a saved state and
        # the samples of the metrics: bound their count before any array is sized by it.
        periods = self.solver.t_end_s / self.period_s
        if periods > MAX_PERIODS:
            key, value = (("drive.period_s", self.drive.period_s)
                          if self.drive.period_s is not None else
                          (f"field.{self.field.PERIOD_KEY}",
                           getattr(self.field, self.field.PERIOD_KEY)))
            raise ParameterError(
                key, value,
                f"gives {periods:.3g} periods (2 stroke switches each) in solver.t_end_s = "
                f"{self.solver.t_end_s} s; at most {MAX_PERIODS} (raise the period or shorten "
                "t_end_s)")
        self.initial.joint_angles(self.geometry.joints)
        self.drive.check_chain(self.geometry.links)

    @property
    def period_s(self) -> float | None:
        """The run's period [s]: the drive's, or the field's for free joints. Cycles, the
        settled metrics and the metric grid count in it."""
        return self.drive.period_s if self.drive.period_s is not None else self.field.period_s

    @classmethod
    def section_kinds(cls, section: str) -> tuple[type, ...]:
        """Every class a section can be (its kinds for the drive and the field)."""
        if section == "drive":
            return tuple(DRIVES.values())
        if section == "field":
            return tuple(LOADS.values())
        return (cls.__dataclass_fields__[section].default_factory,)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None) -> RunParams:
        data = dict(data or {})
        for key in data:
            if key not in cls.SECTIONS:
                raise ParameterError(key, data[key],
                                     f"unknown section; known: {list(cls.SECTIONS)}")
            if data[key] is not None and not isinstance(data[key], Mapping):
                raise ParameterError(key, data[key], "must be a mapping of parameters")
        kinds = {}
        for section, registry, default in (("drive", DRIVES, "torque"), ("field", LOADS, "none")):
            values = dict(data.get(section) or {})
            kind = values.get("kind", default)
            if kind not in registry:
                raise ParameterError(f"{section}.kind", kind, f"must be one of {sorted(registry)}")
            kinds[section] = registry[kind].from_dict(values)
        return cls(
            geometry=Geometry.from_dict(data.get("geometry")),
            fluid=Fluid.from_dict(data.get("fluid")),
            drive=kinds["drive"],
            field=kinds["field"],
            initial=Initial.from_dict(data.get("initial")),
            solver=Solver.from_dict(data.get("solver")),
        )

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return {name: getattr(self, name).to_dict() for name in self.SECTIONS}

    @classmethod
    def from_yaml(cls, text: str) -> RunParams:
        from ..core.yamlio import load_yaml

        return cls.from_dict(load_yaml(text))

    def to_yaml(self) -> str:
        import yaml

        return yaml.safe_dump(self.to_dict(), sort_keys=False)

    def with_overrides(self, overrides: Mapping[str, Any]) -> RunParams:
        """A copy with dotted keys replaced, e.g. ``{"fluid.n": 0.2, "drive.period_s": 6}``.

        Changing ``drive.kind`` starts that drive from its own defaults, keeping only the keys
        set in the same call."""
        return RunParams.from_dict(apply_overrides(self.to_dict(), overrides))
