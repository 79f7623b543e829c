"""The shipped workflow config and its schema agree with the package."""

import dataclasses

import yaml

from scallop.params import (Fluid, FourierGait, Geometry, Initial, PolygonGait, PrescribedDrive,
                            Solver, TorqueDrive)
from scallop.scenarios import SCENARIOS
from scallop.pipeline.sweeps import DEFAULT_CHUNK_SIZE, build_plan
from workflow_runs import ROOT, snakemake

SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
CONFIG = yaml.safe_load((ROOT / "config/config.yaml").read_text())
SECTIONS = {"geometry": [Geometry], "fluid": [Fluid], "initial": [Initial], "solver": [Solver],
            "drive": [TorqueDrive, PrescribedDrive, PolygonGait, FourierGait]}


def test_schema_documents_every_parameter_with_the_package_default():
    base = SCHEMA["properties"]["base"]["properties"]
    for section, classes in SECTIONS.items():
        documented = base[section]["properties"]
        fields = {}  # the torque drive's defaults win where both drives have a key
        for cls in classes:
            for f in dataclasses.fields(cls):
                fields.setdefault(f.name, f.default)
        assert set(documented) == set(fields), section
        for name, spec in documented.items():
            assert spec.get("description"), f"{section}.{name} has no description"
            if name != "kind":
                assert spec["default"] == fields[name], f"{section}.{name}"


def test_every_schema_key_has_a_description_and_default():
    for key, spec in SCHEMA["properties"].items():
        assert spec.get("description"), key
        if key != "scenarios":
            assert "default" in spec, key
    assert SCHEMA["properties"]["chunk_size"]["default"] == DEFAULT_CHUNK_SIZE


def test_config_holds_the_paper_scenarios_and_the_three_tables():
    for name, (changes, _) in SCENARIOS.items():
        assert CONFIG["scenarios"][name] == changes
    grids: dict[str, list] = {}
    for sweep in CONFIG["sweeps"].values():
        for key, values in sweep["grid"].items():
            grids.setdefault(key, []).extend(values)
    assert min(grids["fluid.n"]) <= 0.2 and max(grids["fluid.n"]) >= 1.0
    assert min(grids["fluid.mu0_Pa_s"]) <= 0.1 and max(grids["fluid.mu0_Pa_s"]) >= 1.0
    assert min(grids["drive.period_s"]) <= 2.0 and max(grids["drive.period_s"]) >= 8.0
    assert any(s["mode"] == "product" for s in CONFIG["sweeps"].values())
    build_plan(CONFIG)  # every point of the default config is a valid run


def test_workflow_lints_clean(tmp_path):
    proc = snakemake(ROOT, "--lint")
    assert "Congratulations, your workflow is in a good condition!" in proc.stdout + proc.stderr
