"""Out-of-range sweep options are refused before any work: exit 2 and one line naming them."""

from __future__ import annotations

from pathlib import Path

import pytest

from pfaffian import cli
from pfaffian.errors import ValidationError
from pfaffian.experiments import cluster as cluster_module
from pfaffian.experiments.cluster import check_workers
from pfaffian.experiments.sweep import run_sweep
from pfaffian.experiments.sweep_batches import MAX_BATCH_SIZE, check_batch_size

DEMO = Path(__file__).resolve().parents[2] / "scenarios" / "sweep-demo.toml"


@pytest.fixture
def two_cores(monkeypatch):
    monkeypatch.setattr(cluster_module, "usable_cores", lambda: 2)


@pytest.mark.parametrize(
    ("option", "value", "allowed"),
    [
        ("--workers", "500", "an integer from 1 to 8 (4 × 2 cores)"),
        ("--workers", "0", "an integer from 1 to 8 (4 × 2 cores)"),
        ("--batch-size", "0", f"an integer from 1 to {MAX_BATCH_SIZE}"),
        ("--batch-size", str(MAX_BATCH_SIZE + 1), f"an integer from 1 to {MAX_BATCH_SIZE}"),
    ],
)
def test_cli_refuses_out_of_range_options(option, value, allowed, two_cores, tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["sweep", str(DEMO), "--out", str(out), option, value]) == 2
    err = capsys.readouterr().err
    assert err == f"pfaffian: error: {option}: is {value} (allowed: {allowed})\n"
    assert not out.exists()  # refused before any work


def test_run_sweep_bounds_local_workers(two_cores, tmp_path):
    with pytest.raises(ValidationError) as info:
        run_sweep(DEMO, tmp_path / "out", workers=9, progress=False)
    assert info.value.field == "workers" and "from 1 to 8" in str(info.value)
    assert not (tmp_path / "out").exists()


def test_workers_of_an_existing_cluster_have_no_local_bound(two_cores):
    assert check_workers(500, local=False) == 500
    assert check_workers(None, local=True) is None
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValidationError):
            check_workers(bad, local=False)
    assert check_batch_size(None) is None and check_batch_size(MAX_BATCH_SIZE) == MAX_BATCH_SIZE
