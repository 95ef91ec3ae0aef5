"""What a `pfaffian simulate` of a shipped vehicle imports: no plotting, tables or scipy."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: Runs the command line and writes the names in sys.modules at exit (after everything ran).
HOOK = """
import atexit, json, runpy, sys
out = sys.argv[1]
atexit.register(lambda: open(out, "w").write(json.dumps(sorted(sys.modules))))
sys.argv = ["pfaffian", *sys.argv[2:]]
runpy.run_module("pfaffian.cli", run_name="__main__")
"""

#: Not needed by a run without files: dask and the tables of sweeps, netCDF and plotting,
#: and the parts of scipy the start used to import (the gains' expm: pfaffian.control.expm;
#: the TPBVP cross-check and the signal filters are imported where used).
NOT_IMPORTED = (
    "dask", "distributed", "xarray", "matplotlib", "pandas", "pyarrow", "netCDF4",
    "scipy.linalg", "scipy.integrate", "scipy.signal", "scipy.optimize",
)  # fmt: skip


def test_simulate_from_an_empty_cache_imports_only_what_it_needs(tmp_path: Path) -> None:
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
    command = ["simulate", str(scenario), "--controller", "ors", "--json"]
    done = subprocess.run(
        [sys.executable, str(hook), str(modules), *command],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["steps"] == 200
    loaded = set(json.loads(modules.read_text()))
    assert "pfaffian.experiments.case" in loaded and "numba" in loaded  # the hook saw the run
    assert sorted(loaded & set(NOT_IMPORTED)) == []
    # no symbolic derivation: the cache holds the shipped source under its key, and no
    # description-keyed entry (which only a derivation writes)
    stored = sorted(p.name for p in (tmp_path / "cache" / "kernels").glob("source_*"))
    assert len(stored) == 1 and stored[0].startswith("source_alias_"), stored
