"""What a `pfaffian simulate` of a shipped vehicle imports: no sympy, plotting, tables or scipy."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: Runs the command line and writes the names in sys.modules at exit (after everything ran).
HOOK = """
import atexit, json, runpy, sys
out = sys.argv[1]
atexit.register(lambda: open(out, "w").write(json.dumps(sorted(sys.modules))))
sys.argv = ["pfaffian", *sys.argv[2:]]
runpy.run_module("pfaffian.cli", run_name="__main__")
"""

#: Not needed by a run without files: sympy (the derivation: a run of a cached or shipped
#: model has the generated source), dask and the tables of sweeps, netCDF and plotting, and
#: the parts of scipy the start used to import (the gains' expm: pfaffian.control.expm; the
#: TPBVP cross-check and the signal filters are imported where used).
NOT_IMPORTED = (
    "sympy", "dask", "distributed", "xarray", "matplotlib", "pandas", "pyarrow", "netCDF4",
    "scipy.linalg", "scipy.integrate", "scipy.signal", "scipy.optimize",
)  # fmt: skip

#: The shipped scenarios of the rolling plant: every vehicle at its default parameters.
SCENARIOS = sorted(
    [*(ROOT / "scenarios").glob("paper*.toml"), *(ROOT / "scenarios" / "vehicles").glob("*.toml")]
)

#: Reads every such scenario and every shipped vehicle's record (parameters, ranges,
#: variants, outline, input units), builds each scenario's case from a model loaded without
#: derivation (the shipped source; numba's JIT disabled) and prints which of the symbolic
#: modules were imported.
RECORDS = """
import json, sys
from pfaffian.experiments.case import build_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.models.vehicle import VEHICLE_NAMES, vehicle_by_name
for name in VEHICLE_NAMES:
    vehicle = vehicle_by_name(name)
    defaults = vehicle.default_parameters()
    vehicle.check_parameters and vehicle.check_parameters(defaults)
    vehicle.check_uncertainty(vehicle.uncertainty_defaults)
    vehicle.outline(defaults)
    [vehicle.input_unit(k) for k in vehicle.torque_groups]
scenarios = sys.argv[1:]
for path in scenarios:
    build_case(load_scenario(path), "ors")
print(json.dumps([len(scenarios), sorted(m for m in sys.modules if m.split(".")[0] == "sympy"
    or m in ("pfaffian.mechanics.system", "pfaffian.mechanics.reduction"))]))
"""


@pytest.mark.parametrize("output", ["--json", "table"])
def test_simulate_from_an_empty_cache_imports_only_what_it_needs(
    tmp_path: Path, output: str
) -> None:
    # a short paper scenario; numba's JIT disabled (the same imports, minus numba's own
    # target initialisation, which loads scipy.linalg.cython_blas for np.dot: the only
    # scipy.linalg a compiled run imports); an empty cache: the shipped source is used
    text = (ROOT / "scenarios" / "paper.toml").read_text()
    text = text.replace("duration_s = 120.0", "duration_s = 0.2")
    text = text.replace("steady_state_start_s = 15.0", "steady_state_start_s = 0.1")
    scenario = tmp_path / "short.toml"
    scenario.write_text(text)
    hook, modules = tmp_path / "hook.py", tmp_path / "modules.json"
    hook.write_text(HOOK)
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PFAFFIAN_CACHE_DIR": str(tmp_path / "cache")}
    # the metrics as JSON, or as the markdown table (pfaffian.plotting.tables: the plotting
    # package's figures, and matplotlib, are imported only when first read)
    command = ["simulate", str(scenario), "--controller", "ors"]
    command += ["--json"] if output == "--json" else []
    done = subprocess.run(
        [sys.executable, str(hook), str(modules), *command],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    if output == "--json":
        assert json.loads(done.stdout)["steps"] == 200
    else:
        header = done.stdout.splitlines()[0]
        assert header.startswith("|") and "ORS" in header  # the metrics table's first row
    loaded = set(json.loads(modules.read_text()))
    assert "pfaffian.experiments.case" in loaded and "numba" in loaded  # the hook saw the run
    assert sorted(loaded & set(NOT_IMPORTED)) == []
    # no symbolic derivation: the cache holds the shipped source under its key, and no
    # description-keyed entry (which only a derivation writes)
    stored = sorted(p.name for p in (tmp_path / "cache" / "kernels").glob("source_*"))
    assert len(stored) == 1 and stored[0].startswith("source_alias_"), stored


def test_shipped_records_and_cases_import_no_sympy(tmp_path: Path) -> None:
    # the vehicles' numbers live in sympy-free modules (models/*_data.py, payload_data.py);
    # their derivation is imported only by a cache miss
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PFAFFIAN_CACHE_DIR": str(tmp_path / "cache")}
    done = subprocess.run(
        [sys.executable, "-c", RECORDS, *map(str, SCENARIOS)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    count, symbolic = json.loads(done.stdout.splitlines()[-1])
    assert count == len(SCENARIOS) and symbolic == []
    # nothing was derived: every case came from a shipped source
    stored = {p.name[:13] for p in (tmp_path / "cache" / "kernels").glob("source_*")}
    assert stored == {"source_alias_"}, stored
