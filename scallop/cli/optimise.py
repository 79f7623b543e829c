"""``scallop optimise``: the best stroke of the torque-driven scallop, or the best imposed
gait of an overdamped chain."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ..params import ParameterError, RunParams, parse_assignment, parse_assignments
from .common import check_output_dir

STROKE_OBJECTIVES = ("speed", "efficiency")
GAIT_OBJECTIVES = ("displacement", "gsp_efficiency")  # and "efficiency"
GAIT_PROBLEM_HELP = (
    "--problem gait: the imposed Fourier gait of an overdamped N-link chain (the scenario's "
    "chain and fluid, drive.period_s fixed) with the largest displacement per cycle along the "
    "body's mean direction, the largest efficiency (displacement per cycle / dissipated energy "
    "per cycle [m/J], with --min-displacement-body-lengths required), or the largest "
    "GeometricSystemPlotter efficiency (displacement in total lengths / the gait's length in "
    "the power metric, dimensionless with b_par of link 1 and the total length); variables: "
    "the cosine and sine coefficients of every joint angle (odd harmonics 1..2K-1 about the "
    "straight shape, or the means and harmonics 1..K); constraint: |pi - alpha_j(t)| <= "
    "--angle-bound-rad at 128 instants per period. SLSQP fed by forward-mode derivatives "
    "through one cycle of the overdamped model, from three first-harmonic waves. Writes "
    "optimum.parquet (the optimum, the best start and, for three links, "
    "GeometricSystemPlotter's stored optimal gaits in the same model), history.parquet, "
    "starts.parquet, loop.png, loops.png and optimum.rrd.")


#: The options of one problem, with their defaults: given a value with the other problem, an
#: error (they would be ignored).
STROKE_OPTIONS = {"direction": "forward", "fluid": "both", "peak_torque_N_m": 6e-14,
                  "waveform": "square"}
GAIT_OPTIONS = {"scenario": "purcell_circle", "links": None, "harmonics": 3, "family": "odd",
                "angle_bound_rad": 2.0, "min_displacement_body_lengths": None}
#: The drive keys ``--set`` may give: the period (every other drive key is a variable of the
#: optimisation or fixed by it).
SET_DRIVE_KEYS = ("drive.period_s",)


def add_parser(sub) -> None:
    opt = sub.add_parser(
        "optimise", help="the best stroke of the scallop, or the best gait of a chain",
        description="Find the square-wave stroke (opening fraction d and opening torque "
        "tau_open; the closing torque balanced, so the gait is periodic) with the largest "
        "settled speed [m/s] or the largest efficiency (axial displacement per cycle / fluid "
        "dissipation per cycle [m/J]), subject to: tau_open <= the peak torque and the "
        "balanced tau_close <= the peak torque; no collision (alpha at the end of the opening "
        "stroke <= 2 pi - margin, at the end of the closing stroke >= margin, margin 0.05 "
        "rad); d in [0.1, 0.9] and tau_open in [0.1, 1] x the peak torque. SLSQP fed by "
        "forward-mode derivatives through the solver, from several starts, in the base "
        "(paper's Carreau) fluid and the Newtonian one (n = 1); each evaluation simulates "
        "four periods and averages the last two. Writes optimum.parquet (the optimum beside "
        "the paper's asymmetric stroke d = 0.75, tau_open = 2.5e-14 N m), history.parquet "
        "(objective, constraints and step of every iteration), starts.parquet, "
        "stroke_<fluid>.png and optimum_<fluid>.rrd; progress on stderr. With --waveform "
        "smooth: the smooth torque (drive.kind smooth_torque: tanh edges of width s T and two "
        "Fourier harmonics), 7 variables: d in [0.1, 0.9], tau_open in [0.1, 1] x the peak "
        "torque, s in [0.002, 0.1], the cosine and sine amplitudes of harmonics 1 and 2 in "
        "[-0.3, 0.3] x the peak torque; the closing amplitude balanced; the peak torque "
        "bound |tau(t)| <= the peak torque at 256 instants of the period; no collision: the "
        "largest alpha of the last period <= 2 pi - margin and the smallest >= margin.",
        epilog=GAIT_PROBLEM_HELP,
    )
    opt.add_argument("--objective", default=None, choices=STROKE_OBJECTIVES + GAIT_OBJECTIVES,
                     help="stroke: maximise the settled speed (default) or the efficiency; "
                     "gait: the displacement per cycle (default), the efficiency per "
                     "dissipated energy or the GeometricSystemPlotter efficiency (per metric "
                     "length)")
    opt.add_argument("--direction", default=STROKE_OPTIONS["direction"],
                     choices=("forward", "backward"),
                     help="swim forward along the initial body axis (the paper's asymmetric "
                     "stroke in the Carreau fluid) or backward (every stroke, in the Newtonian "
                     "fluid, where inertia alone breaks the symmetry); default: forward")
    opt.add_argument("--fluid", default=STROKE_OPTIONS["fluid"],
                     choices=("carreau", "newtonian", "both"),
                     help="default: both")
    opt.add_argument("--peak-torque-N-m", type=float, metavar="TAU",
                     default=STROKE_OPTIONS["peak_torque_N_m"],
                     help="bound on both torque amplitudes [N m]; default 6e-14, just above "
                     "the paper's asymmetric stroke (balanced tau_close 5.85e-14 N m)")
    opt.add_argument("--set", dest="assignments", action="append", default=[],
                     metavar="KEY=VALUE", help="override a base parameter (geometry, fluid, "
                     "drive.period_s, solver), e.g. drive.period_s=6; repeatable")
    opt.add_argument("--out-dir", type=Path, required=True, metavar="DIR",
                     help="directory for the results")
    opt.add_argument("--no-recording", action="store_true", help="skip the Rerun recordings")
    _gait_options(opt)
    opt.add_argument("--waveform", default=STROKE_OPTIONS["waveform"], choices=("square", "smooth"),
                     help="the torque waveform optimised: the paper's square wave (2 "
                     "variables) or the smooth wave (7 variables); default: square")


def _gait_options(opt) -> None:
    """The options of ``scallop optimise --problem gait``."""
    opt.add_argument("--problem", default="stroke", choices=("stroke", "gait"),
                     help="stroke: the torque-driven scallop's square wave (default); gait: "
                     "an imposed Fourier gait of an overdamped chain (below)")
    gait = opt.add_argument_group("imposed gait (--problem gait)")
    gait.add_argument("--scenario", default=GAIT_OPTIONS["scenario"],
                      help="chain scenario giving the chain, fluid and period; default: "
                      "purcell_circle (Purcell's swimmer, drag ratio 2, T = 1 s)")
    gait.add_argument("--links", type=int, default=None, metavar="N",
                      help="number of links (>= 3); default: the scenario's")
    gait.add_argument("--harmonics", type=int, default=GAIT_OPTIONS["harmonics"], metavar="K",
                      help="harmonics per joint: 1, 3, ..., 2K-1 (odd family) or 1..K (full); "
                      "default 3, which holds GeometricSystemPlotter's stored gaits")
    gait.add_argument("--family", default=GAIT_OPTIONS["family"], choices=("odd", "full"),
                      help="odd: about the straight shape, no net rotation (default); full: "
                      "the means and every harmonic")
    gait.add_argument("--angle-bound-rad", type=float, metavar="B",
                      default=GAIT_OPTIONS["angle_bound_rad"],
                      help="|pi - alpha_j(t)| <= B [rad]; default 2.0 (a three-link 'C' "
                      "closes at 2 pi / 3 = 2.094)")
    gait.add_argument("--min-displacement-body-lengths", type=float, default=None,
                      metavar="D", help="required displacement per cycle [total lengths]; "
                      "needed by --objective efficiency")


def check_options(args) -> None:
    """Before any work: no option of the other problem, no drive key --set would not change
    (the others are the optimiser's variables, or set by --waveform), an --out-dir that can
    be made and written."""
    other, problem = ((GAIT_OPTIONS, "gait") if args.problem == "stroke"
                      else (STROKE_OPTIONS, "stroke"))
    for name, default in other.items():
        if getattr(args, name) != default:
            raise ParameterError(f"--{name.replace('_', '-')}", getattr(args, name),
                                 f"is an option of --problem {problem}, not of --problem "
                                 f"{args.problem}")
    for key, value in parse_assignments(args.assignments).items():
        if key.startswith("drive.") and key not in SET_DRIVE_KEYS:
            raise ParameterError(key, value, f"is not read by --problem {args.problem}: the "
                                 "drive is what it optimises; --set takes drive.period_s and "
                                 "the geometry, fluid, initial and solver keys")
    check_output_dir("--out-dir", args.out_dir)


def run(args) -> int:
    check_options(args)
    if args.problem == "gait":
        return _optimise_gait(args)
    args.objective = args.objective or "speed"
    if args.objective not in STROKE_OBJECTIVES:
        raise ParameterError("--objective", args.objective,
                             f"the stroke problem has the objectives {list(STROKE_OBJECTIVES)}")
    base = RunParams().with_overrides(dict(parse_assignment(a) for a in args.assignments))
    if base.drive.kind not in ("torque", "smooth_torque"):
        raise ParameterError("drive.kind", base.drive.kind, "optimise needs a torque drive "
                             "(torque or smooth_torque)")
    if not (math.isfinite(args.peak_torque_N_m) and args.peak_torque_N_m > 0):
        raise ParameterError("--peak-torque-N-m", args.peak_torque_N_m, "must be > 0")
    from tqdm import tqdm

    from ..analysis.optimise import CONSTRAINTS
    from ..model.jaxconfig import enable_compilation_cache
    from ..pipeline.optimisation import FLUIDS, run_optimisation, summary_lines

    enable_compilation_cache()
    fluids = tuple(FLUIDS) if args.fluid == "both" else (args.fluid,)
    bar = tqdm(desc="optimise", unit="it", file=sys.stderr)

    def progress(fluid, row):
        bar.update(1)
        worst = min(row[c] for c in CONSTRAINTS)
        bar.set_postfix_str(f"{fluid} start {row['start']} objective {row['objective']:.4e} "
                            f"min constraint {worst:+.1e} step {row['step_unit']:.1e}")

    table = run_optimisation(base, args.out_dir, args.objective, fluids, args.peak_torque_N_m,
                             progress=progress, recordings=not args.no_recording,
                             direction=1 if args.direction == "forward" else -1,
                             waveform=args.waveform)
    bar.close()
    print("\n".join(summary_lines(table)))
    return 0


def _optimise_gait(args) -> int:
    from ..analysis.gait_optimise import GaitProblem
    from ..scenarios import CHAIN_SCENARIOS, scenario_params

    if args.scenario not in CHAIN_SCENARIOS:
        raise ParameterError("--scenario", args.scenario,
                             f"must be a chain scenario: {sorted(CHAIN_SCENARIOS)}")
    objective = args.objective or "displacement"
    overrides = dict(parse_assignment(a) for a in args.assignments)
    if args.links is not None:
        if args.links < 3:
            raise ParameterError("--links", args.links, "a loop in shape space needs N >= 3")
        overrides["geometry.links"] = args.links
    # The problem reads the scenario's chain, fluid and period; its drive is the optimised
    # Fourier gait, whatever the scenario's kind (a polygon's timing, a wave's phase lag).
    start = scenario_params(args.scenario, overrides)
    base = start.with_section("drive", {"kind": "fourier", "period_s": start.drive.period_s})
    try:
        problem = GaitProblem(base, objective, args.harmonics, args.family,
                              args.angle_bound_rad,
                              min_body_lengths=args.min_displacement_body_lengths)
    except ParameterError as err:  # name the option, not the field
        option = {"objective": "--objective", "harmonics": "--harmonics",
                  "bound_rad": "--angle-bound-rad", "geometry.links": "--links",
                  "min_body_lengths": "--min-displacement-body-lengths"}.get(err.name, err.name)
        reason = str(err).split(": ", 1)[1]
        raise ParameterError(option, err.value, reason) from None
    from tqdm import tqdm

    from ..model.jaxconfig import enable_compilation_cache
    from ..pipeline.gait_optimisation import run_gait_optimisation, summary_lines

    enable_compilation_cache()
    bar = tqdm(desc="optimise gait", unit="it", file=sys.stderr)

    def progress(row):
        bar.update(1)
        bar.set_postfix_str(f"start {row['start']} objective {row['objective']:.5e} "
                            f"min constraint {row['min_constraint']:+.1e} "
                            f"step {row['step_rad']:.1e} rad")

    table = run_gait_optimisation(problem, args.out_dir, progress=progress,
                                  recordings=not args.no_recording)
    bar.close()
    print("\n".join(summary_lines(table)))
    return 0
