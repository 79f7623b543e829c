"""Lie brackets of vector fields, exactly, by automatic differentiation; the Philip Hall basis.

No physics here. Convention: ``[f, g](z) = Dg(z) f(z) - Df(z) g(z)``.

Two ways to evaluate a bracket, which agree to rounding (a test checks it):

- ``word_field`` nests ``lie_bracket`` closures, each a ``jax.jvp``: a bracket is an ordinary
  function of z, to any depth, at any state. Each level differentiates the whole level below,
  so the traced program grows about fourfold per level: for the scallop's fields the 14 Hall
  brackets to depth 3 take ~15 s to compile, and depth 4 takes minutes.
- ``taylor_coefficients`` differentiates the generators once, to order k - 1, at one state
  (nested ``jax.jacfwd``, one compiled program); ``bracket_values`` then forms every bracket of
  length <= k from those Taylor coefficients by the Leibniz rule, in NumPy. A bracket of
  length k at z depends on the generators only through their derivatives of order < k, so
  this is exact, and it shares all the differentiation between the brackets of a basis.

A bracket word is a generator index ``i`` (the field ``f_i``) or a pair ``(u, v)`` for ``[u, v]``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial

import jax
import numpy as np
from jax import Array

VectorField = Callable[[Array], Array]
Word = int | tuple["Word", "Word"]

__all__ = [
    "VectorField", "Word", "lie_bracket", "word_field", "word_length", "word_name",
    "hall_basis", "witt_dimension", "taylor_coefficients", "bracket_values",
]


def lie_bracket(f: VectorField, g: VectorField) -> VectorField:
    """The field ``[f, g](z) = Dg(z) f(z) - Df(z) g(z)``, derivatives by forward-mode AD."""

    def bracket(z: Array) -> Array:
        return jax.jvp(g, (z,), (f(z),))[1] - jax.jvp(f, (z,), (g(z),))[1]

    return bracket


def word_field(word: Word, fields: Sequence[VectorField]) -> VectorField:
    """The bracket ``word`` of ``fields`` as a function of z (nested ``lie_bracket``)."""
    if isinstance(word, int):
        return fields[word]
    return lie_bracket(word_field(word[0], fields), word_field(word[1], fields))


def word_length(word: Word) -> int:
    """Number of generators in the word (its depth as a bracket: f_i has length 1)."""
    return 1 if isinstance(word, int) else word_length(word[0]) + word_length(word[1])


def word_name(word: Word, names: Sequence[str] | None = None) -> str:
    """Readable form, e.g. ``'[f0,[f0,f1]]'``; ``names`` labels the generators (default f0, f1)."""
    if isinstance(word, int):
        return names[word] if names is not None else f"f{word}"
    return f"[{word_name(word[0], names)},{word_name(word[1], names)}]"


def hall_basis(n_generators: int, depth: int) -> list[Word]:
    """The Philip Hall basis of the free Lie algebra on generators 0 < 1 < ... up to ``depth``.

    Hall words in basis order: shorter words first, generators in index order, and words of one
    length in the order they are generated. ``[u, v]`` is a Hall word iff u and v are Hall words
    with u < v and either v is a generator or v = [v', v''] with v' <= u (Murray, Li & Sastry,
    *A Mathematical Introduction to Robotic Manipulation*, sec. 7.2). The number of words of
    length n is Witt's (1/n) sum_{d | n} mu(d) m^(n/d): 3, 3, 8, 18 for m = 3 generators."""
    if n_generators < 1 or depth < 1:
        raise ValueError(f"need n_generators >= 1 and depth >= 1, got {n_generators}, {depth}")
    basis: list[Word] = list(range(n_generators))
    length = {w: 1 for w in basis}
    for n in range(2, depth + 1):
        rank = {w: i for i, w in enumerate(basis)}
        new: list[Word] = []
        for u in basis:
            for v in basis:
                if length[u] + length[v] != n or not rank[u] < rank[v]:
                    continue
                if isinstance(v, tuple) and not rank[v[0]] <= rank[u]:
                    continue
                new.append((u, v))
        for w in new:
            length[w] = n
        basis.extend(new)
    return basis


def _one_order_more(g):
    """From ``g: z -> (D^r F, [F, ..., D^r F])`` make ``z -> (D^(r+1) F, [F, ..., D^(r+1) F])``:
    one forward-mode pass per order, every lower order kept from the same trace."""

    def h(z):
        top, lower = jax.jacfwd(g, has_aux=True)(z)
        return top, lower + [top]

    return h


@partial(jax.jit, static_argnums=(0, 1))
def _taylor(fields: Callable[..., Array], order: int, z: Array, args: tuple) -> list[Array]:
    def g(z):
        value = fields(z, *args)
        return value, [value]

    for _ in range(order):
        g = _one_order_more(g)
    return g(z)[1]


def taylor_coefficients(fields: Callable[..., Array], z: Array, order: int,
                        *args) -> list[np.ndarray]:
    """Derivatives ``[F, DF, ..., D^order F]`` at z of stacked fields ``F(z, *args) -> (m, n)``.

    ``D^r F`` has shape ``(m, n, n, ..., n)``: field, component, then r differentiation
    indices. ``fields`` must be hashable and is a static argument: pass a module-level
    function and put the parameters in ``args`` (a pytree of arrays) so one compilation serves
    every parameter value and state of the same shapes."""
    return [np.asarray(d) for d in _taylor(fields, order, z, tuple(args))]


def _leibniz(g: list[np.ndarray], f: list[np.ndarray], r: int) -> np.ndarray:
    """``D^r (Dg . f)`` from the derivatives of g (to r + 1) and f (to r): the sum over the
    subsets S of the r differentiation indices of ``D^(|S|+1) g [f-slot, S] . D^(r-|S|) f``."""
    idx = "cdefghijklmnopqrstuvwxyz"[:r]
    total = 0.0
    for mask in range(2**r):
        inner = "".join(c for i, c in enumerate(idx) if mask >> i & 1)
        outer = "".join(c for i, c in enumerate(idx) if not mask >> i & 1)
        total = total + np.einsum(f"ab{inner},b{outer}->a{idx}", g[len(inner) + 1], f[len(outer)])
    return total


def _bracket_jet(f: list[np.ndarray], g: list[np.ndarray]) -> list[np.ndarray]:
    """Derivatives of ``[f, g]`` at z, one order fewer than the shorter of the two inputs."""
    return [_leibniz(g, f, r) - _leibniz(f, g, r) for r in range(min(len(f), len(g)) - 1)]


def bracket_values(coefficients: Sequence[np.ndarray], words: Sequence[Word]) -> np.ndarray:
    """(n, len(words)): the value at z of each bracket word, from ``taylor_coefficients``.

    The coefficients must reach order ``max(word_length) - 1``. Shared sub-brackets are
    computed once."""
    order = len(coefficients) - 1
    longest = max(word_length(w) for w in words)
    if longest - 1 > order:
        raise ValueError(f"words of length {longest} need derivatives to order {longest - 1}; "
                         f"got {order}")
    m = coefficients[0].shape[0]
    memo: dict[Word, list[np.ndarray]] = {
        i: [np.asarray(d[i]) for d in coefficients] for i in range(m)
    }

    def jet(word: Word) -> list[np.ndarray]:
        if word not in memo:
            memo[word] = _bracket_jet(jet(word[0]), jet(word[1]))
        return memo[word]

    return np.stack([jet(w)[0] for w in words], axis=1)


def witt_dimension(m: int, n: int) -> int:
    """Number of Hall words of length n on m generators: the dimension of the degree-n part
    of the free Lie algebra, (1/n) sum_{d | n} mu(d) m^(n/d) (Witt's formula)."""
    def mobius(d: int) -> int:
        result, k, p = 1, d, 2
        while p * p <= k:
            if k % p == 0:
                k //= p
                if k % p == 0:
                    return 0
                result = -result
            p += 1
        return -result if k > 1 else result

    return sum(mobius(d) * m ** (n // d) for d in range(1, n + 1) if n % d == 0) // n

