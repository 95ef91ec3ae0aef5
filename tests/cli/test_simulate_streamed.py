"""simulate --out streams its files: the same files as the in-memory result, CSV optional."""

import json
from pathlib import Path

import numpy as np
import xarray as xr

from pfaffian import cli

ROOT = Path(__file__).resolve().parents[2]
PAPER = str(ROOT / "scenarios" / "paper.toml")


def test_simulate_writes_streamed_files_and_can_skip_the_csv(tmp_path, capsys):
    both, netcdf_only = tmp_path / "both", tmp_path / "netcdf"
    arguments = ["simulate", PAPER, "--controller", "ors", "--duration", "16"]
    assert cli.main([*arguments, "--out", str(both), "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out)
    assert cli.main([*arguments, "--out", str(netcdf_only), "--no-csv"]) == 0
    capsys.readouterr()
    assert {p.name for p in both.iterdir()} >= {"ors.nc", "ors.csv", "ors_metrics.json"}
    assert not (netcdf_only / "ors.csv").exists()
    with xr.open_dataset(both / "ors.nc") as a, xr.open_dataset(netcdf_only / "ors.nc") as b:
        assert a["time"].size == 1601 and a.sizes == b.sizes
        assert np.array_equal(a["q_full"], b["q_full"])
        table = np.loadtxt(both / "ors.csv", delimiter=",", skiprows=1)
        assert np.array_equal(table[:, 0], a["time"])
    saved = json.loads((both / "ors_metrics.json").read_text())
    assert saved["max_position_error_m"] == metrics["max_position_error_m"]
