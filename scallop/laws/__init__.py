"""Generalised Newtonian fluid laws, one module each, registered here (docs/chain.md, fluid
laws; adding one: docs/extending.md).

Every law is a viscosity ratio R = mu(gdot) / mu0 as a function of x = (lambda gdot)^2
(``base.Law``). ``LAWS`` is the one registry: the fluid section's check, the config schema (a
test checks it), the sensitivities' keys and the model's loads read it. n > 1
(shear-thickening) is allowed for every law but the Cross law.
"""

from __future__ import annotations

from .base import Law
from .carreau import Carreau
from .carreau_yasuda import CarreauYasuda
from .cross import Cross
from .newtonian import Newtonian
from .power_law import PowerLaw

#: fluid.law -> its law
LAWS: dict[str, type[Law]] = {cls.name: cls for cls in (Newtonian, Carreau, CarreauYasuda,
                                                          Cross, PowerLaw)}

__all__ = ["LAWS", "Carreau", "CarreauYasuda", "Cross", "Law", "Newtonian", "PowerLaw"]
