"""Why the native backend cannot run a program; the caller then runs the JAX path."""

from __future__ import annotations


class NativeError(RuntimeError):
    """The native backend cannot run this program (the JAX path can)."""


class NativeUnavailable(NativeError):
    """numba or llvmlite is not installed (the ``native`` extra)."""


class UnsupportedPrimitive(NativeError, NotImplementedError):
    """The traced function uses a primitive (or a form of one) the translator does not
    cover."""
