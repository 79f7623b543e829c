"""Cost of a gradient, in units of one forward run.

    python benchmarks/bench_gradients.py

The paper's asymmetric 100 s run (balanced closing torque, rtol 1e-8): the derivatives of its
settled metrics with respect to 10 parameters (the four of the fluid, period, opening
fraction and opening torque, and link 1's length, thickness and mass) by forward-mode
differentiation through the solver, including the implicit derivative of the balanced
closing torque, against
- one warm forward run of the simulator (20 Hz output, the compiled program), and
- the same rescaled-time solve without derivatives (the metrics only).
Target: the gradient costs at most 5 forward runs. Every timing is the best of several warm
calls, after a first call that compiles, in CPU time of the process (the machine is
shared, and CPU time is what a busy neighbour disturbs least); wall times are printed too.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from scallop.analysis.sensitivity import sensitivities  # noqa: E402
from scallop.model.simulation import resolve_tau_close, simulate  # noqa: E402
from scallop.scenarios import scenario_params  # noqa: E402

WRT = ("fluid.mu0_Pa_s", "fluid.n", "fluid.lambda_s", "fluid.mu_inf_Pa_s", "drive.period_s",
       "drive.opening_fraction", "drive.tau_open_N_m", "geometry.length_1_m",
       "geometry.thickness_1_m", "geometry.mass_1_kg")


def best_of(call, repeats: int = 5) -> tuple[float, float]:
    """(CPU, wall) seconds of the fastest of ``repeats`` warm calls."""
    call()  # compile
    cpu, wall = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        call()
        cpu.append(time.process_time() - start_cpu)
        wall.append(time.perf_counter() - start)
    return min(cpu), min(wall)


def main() -> None:
    params = scenario_params("asymmetric")
    tau, rule = resolve_tau_close(params)
    forward = best_of(lambda: simulate(params, tau_close_N_m=tau))
    metrics_only = best_of(lambda: sensitivities(params, wrt=WRT[:1], tau_close_N_m=tau,
                                                 closing_rule=rule))
    gradient = best_of(lambda: sensitivities(params, wrt=WRT, tau_close_N_m=tau,
                                             closing_rule=rule))
    rows = (("forward run (100 s, 20 Hz output)", forward),
            ("one derivative (rescaled solve, 1 tangent + IFT)", metrics_only),
            (f"gradient, {len(WRT)} parameters ({len(WRT)} tangents + IFT)", gradient))
    for name, (cpu, wall) in rows:
        print(f"{name:52s} cpu {cpu * 1e3:8.1f} ms   wall {wall * 1e3:8.1f} ms")
    print(f"gradient / forward run: {gradient[0] / forward[0]:.2f} in CPU time, "
          f"{gradient[1] / forward[1]:.2f} in wall time (target <= 5)")


if __name__ == "__main__":
    main()
