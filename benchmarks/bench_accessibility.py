"""Speed of the Lie-bracket rank test.

    python benchmarks/bench_accessibility.py [--closures]

Every bracket of the Philip Hall basis to depth 4 (32 brackets, and the paper's eight, which
are among them) at one state, on the dimensionless fields of the paper's Carreau case:
1. cold: in a fresh process, compilation included (the persistent compilation cache is off);
   target: under 20 s on a 2-core machine;
2. warm: the same program at another state and in the other fluid (no recompilation);
3. with ``--closures``: the same brackets to depth 3 only, by nested ``jax.jvp`` closures
   jitted as one function, for comparison with the Taylor-coefficient path that scallop uses.
"""

from __future__ import annotations

import sys
import time

start = time.perf_counter()
import jax  # noqa: E402

jax.config.update("jax_enable_compilation_cache", False)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from scallop.analysis.accessibility import (  # noqa: E402
    FLUIDS,
    PAPER_SET,
    bracket_vectors,
    dimensionless_fields,
    rank_report,
    scales,
)
from scallop.analysis.lie import hall_basis, word_field, word_name  # noqa: E402
from scallop.params import RunParams  # noqa: E402

imported = time.perf_counter() - start

REST = (0.0, 0.0, 0.523, 0.5618, 0.0, 0.0, 0.0, 0.0)
MOVING = (2.65e-05, 1.528e-05, 0.523, 0.8389, 2.85e-05, 1.643e-05, 0.0, 0.3155)


def timed(fn):
    t0 = time.perf_counter()
    result = fn()
    return time.perf_counter() - t0, result


def main() -> None:
    words = hall_basis(3, 4)
    assert set(PAPER_SET) <= set(words)
    carreau = RunParams()
    newtonian = carreau.with_overrides(FLUIDS["newtonian"])
    names = [word_name(w) for w in words]

    cold, vectors = timed(lambda: bracket_vectors(carreau, words, REST))
    warm = min(timed(lambda: bracket_vectors(newtonian, words, MOVING))[0] for _ in range(5))
    rank, report = timed(lambda: rank_report(vectors, names))
    print(f"import scallop                      {imported:7.2f} s")
    print(f"32 Hall brackets to depth 4, cold   {cold:7.2f} s  (compilation included; "
          "target < 20 s)")
    print(f"same, warm (other state and fluid)  {warm * 1e3:7.1f} ms")
    print(f"rank test (SVD + greedy spanning)   {rank * 1e3:7.1f} ms  -> rank {report.rank}")

    if "--closures" in sys.argv[1:]:
        shallow = hall_basis(3, 3)
        fields = dimensionless_fields(carreau)
        z = jnp.asarray(np.asarray(MOVING) * scales(carreau).state)
        fn = jax.jit(lambda z: jnp.stack([word_field(w, fields)(z) for w in shallow], axis=1))
        closures, _ = timed(lambda: np.asarray(fn(z)))
        print(f"nested jvp closures, 14 brackets to depth 3, cold {closures:7.2f} s")


if __name__ == "__main__":
    main()
