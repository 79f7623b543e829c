"""The integrators' compile options: accepted by the installed XLA, actually passed, and
without effect on the arithmetic."""

import jax
import jax.numpy as jnp
import pytest

from scallop.model import integrate, jaxconfig


def _two_chains(x):
    """A loop whose body has two independent chains, what the scheduler option reorders."""
    def body(i, c):
        a, b = c
        return jnp.sin(a) * 1.1 + jnp.exp(-a * a), (1 + jnp.cos(b) ** 2) ** 0.3 + jnp.tanh(b)

    return jax.lax.fori_loop(0, 50, body, (x, 2 * x))


def test_scheduler_leaves_the_results_bit_for_bit():
    x = jnp.linspace(0.1, 1.0, 32)
    for ours, default in zip(jaxconfig.jit(_two_chains)(x), jax.jit(_two_chains)(x)):
        assert jnp.array_equal(ours, default)


def test_integrators_are_compiled_with_the_options(monkeypatch):
    # An option XLA rejects must make the integrator's compilation fail: the options reach it.
    monkeypatch.setattr(jaxconfig, "COMPILER_OPTIONS", {"xla_cpu_scheduler_type": "NO_SUCH"})
    run = integrate.compiled(lambda x: _two_chains(x)[0], (jnp.ones(3),), None)
    with pytest.raises(Exception, match="xla_cpu_scheduler_type"):
        run(jnp.ones(3))
