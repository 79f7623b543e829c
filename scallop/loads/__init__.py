"""External loads: fields acting on the links besides the fluid and the drive, one module
each, registered here (the config's ``field`` section; ``none`` by default).

A kind is a frozen parameter section implementing the protocol of ``base.Load``: the model
asks it for a potential energy of the links' poses and time, and takes the generalised force
and the power from it. ``LOADS`` is the one registry: the parameters, the config schema
(checked against it by a test), the trajectory files and the docs read it. Adding a kind is
one module and one line here (docs/extending.md).

The magnetic kinds (``magnet``: the moments on the links, ``geometry.magnetic_moment_A_m2``)
are uniform fields with a waveform in tesla (``oscillating`` between two directions,
``rotating``, ``fourier``) and the fields of ``sources`` placed in the lab (magpylib-jax).
"""

from __future__ import annotations

from .base import Load
from .fourier import FourierField
from .magnet import MagneticLoad
from .none import NoField
from .oscillating import OscillatingField
from .rotating import RotatingField
from .sources import SourceField

#: field.kind -> its section
LOADS: dict[str, type[Load]] = {
    cls.kind: cls for cls in (NoField, OscillatingField, RotatingField, FourierField,
                              SourceField)}
#: Load.TRACED -> a kind with those traced functions
TRACED: dict[str, type[Load]] = {cls.TRACED: cls for cls in LOADS.values()}


def traced(name: str) -> type[Load]:
    """The load kind whose traced functions are ``name`` (``Load.traced_name``: ``TRACED`` or
    ``TRACED:detail``, the class specialised to the detail)."""
    base, _, detail = name.partition(":")
    return TRACED[base].specialised(detail) if detail else TRACED[base]


__all__ = ["LOADS", "TRACED", "FourierField", "Load", "MagneticLoad", "NoField",
           "OscillatingField", "RotatingField", "SourceField", "traced"]
