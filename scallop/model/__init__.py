"""The physics in JAX and its integration with diffrax.

Importing any module of this package runs ``scallop.model.jaxconfig`` first: it turns on
JAX's float64 mode for the whole process (``jax_enable_x64``; the model needs it for
tolerances of 1e-8 and the third derivatives of the accessibility analysis) and, unless set,
``EQX_ON_ERROR=nan`` for equinox. See ``scallop.model.jaxconfig``.
"""

from . import jaxconfig  # noqa: F401  (float64 before any model array is made)
