"""The runs tree's folders depend on each point alone."""

import copy

from workflow_runs import load_config

from scallop.pipeline.sweeps import build_plan

TINY = load_config("tiny_config.yaml")


def paths(config) -> dict[str, list[str]]:
    return {name: [p.path for p in points] for name, points in build_plan(config).sweeps.items()}


def test_adding_a_sweep_or_rechunking_moves_no_other_point():
    grown = copy.deepcopy(TINY)
    grown["sweeps"]["length"] = {"scenario": "asymmetric",
                                 "grid": {"geometry.length_1_m": [0.6e-3, 1.0e-3]}}
    grown["chunk_size"] = 1
    before, after = paths(TINY), paths(grown)
    assert {k: v for k, v in after.items() if k != "length"} == before
    assert len(set(after["length"])) == 2


def test_a_point_id_changes_with_its_parameters_only():
    plan = build_plan(TINY)
    ids = [p.id for points in plan.sweeps.values() for p in points]
    # the same parameters in two sweeps share an id (the folder differs by the sweep)
    assert len({(p.sweep, p.id) for points in plan.sweeps.values() for p in points}) == len(ids)
    [asym] = [p for p in plan.sweeps["scenarios"] if p.scenario == "asymmetric"]
    assert asym.id in [p.id for p in plan.sweeps["n"]]  # fluid.n = 0.3 is the scenario's own
    changed = copy.deepcopy(TINY)
    changed["scenarios"]["asymmetric"]["fluid.lambda_s"] = 0.6
    moved = {p.scenario: p.id for p in build_plan(changed).sweeps["scenarios"]}
    kept = {p.scenario: p.id for p in plan.sweeps["scenarios"]}
    assert moved["asymmetric"] != kept["asymmetric"]
    assert {k: v for k, v in moved.items() if k != "asymmetric"} == \
        {k: v for k, v in kept.items() if k != "asymmetric"}
