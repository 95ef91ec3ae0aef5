"""save_figure writes PNG and SVG atomically: both files, no temporary leftovers, no partials."""

import os

import matplotlib.image as mpimg
import pytest
from matplotlib.figure import Figure

from pfaffian.plotting import save_figure


def small_figure():
    fig = Figure(figsize=(2.0, 1.5))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1])
    ax.set_xlabel("time (s)")
    return fig


def test_writes_png_and_svg(tmp_path):
    paths = save_figure(small_figure(), tmp_path / "figs", "demo")
    assert [p.name for p in paths] == ["demo.png", "demo.svg"]
    assert sorted(os.listdir(tmp_path / "figs")) == ["demo.png", "demo.svg"]
    image = mpimg.imread(paths[0])
    assert image.shape[1] >= 2.0 * 150 and image.shape[0] >= 1.5 * 150  # dpi ≥ 150
    svg = paths[1].read_text()
    assert svg.lstrip().startswith("<?xml") and "</svg>" in svg


def test_overwrites_atomically(tmp_path):
    save_figure(small_figure(), tmp_path, "demo")
    first = (tmp_path / "demo.png").read_bytes()
    save_figure(small_figure(), tmp_path, "demo", dpi=300)
    assert (tmp_path / "demo.png").read_bytes() != first
    assert sorted(os.listdir(tmp_path)) == ["demo.png", "demo.svg"]


@pytest.mark.parametrize("failing", ["png", "svg"])
def test_failure_leaves_nothing(tmp_path, monkeypatch, failing):
    fig = small_figure()
    original = fig.savefig

    def savefig(target, *args, format=None, **kwargs):
        original(target, *args, format=format, **kwargs)  # write part of the output...
        if format == failing:
            raise OSError("disk full")  # ...then fail

    monkeypatch.setattr(fig, "savefig", savefig)
    with pytest.raises(OSError, match="disk full"):
        save_figure(fig, tmp_path, "demo")
    assert os.listdir(tmp_path) == []


def test_failure_keeps_previous_files(tmp_path, monkeypatch):
    save_figure(small_figure(), tmp_path, "demo")
    before = {name: (tmp_path / name).read_bytes() for name in os.listdir(tmp_path)}
    fig = small_figure()

    def broken(*args, **kwargs):
        raise RuntimeError("renderer crashed")

    monkeypatch.setattr(fig, "savefig", broken)
    with pytest.raises(RuntimeError):
        save_figure(fig, tmp_path, "demo")
    after = {name: (tmp_path / name).read_bytes() for name in os.listdir(tmp_path)}
    assert after == before


@pytest.mark.parametrize("stem, dpi", [("", 200), ("a/b", 200), ("ok", 100)])
def test_rejects_bad_arguments(tmp_path, stem, dpi):
    with pytest.raises(ValueError):
        save_figure(small_figure(), tmp_path, stem, dpi=dpi)
