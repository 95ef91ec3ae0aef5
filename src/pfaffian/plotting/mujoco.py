"""The files a MuJoCo run adds to its result folder: the model, its timing, an animation."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pfaffian.experiments.mujoco_case import scenario_description, scenario_mjcf
from pfaffian.experiments.scenario import Scenario
from pfaffian.files import dumps_json
from pfaffian.plants.mujoco.loop import LoopTiming
from pfaffian.plotting.animation import FRAMES, write_animation
from pfaffian.sim.result import SimulationResult

#: Simulated time between the frames of a run's film (at most FRAMES frames), s.
FRAME_EVERY_S = 0.5


def mujoco_record(timing: LoopTiming) -> dict[str, Any]:
    """What the JSON output adds for a MuJoCo run.

    Parameters
    ----------
    timing : LoopTiming
        The run's timing.

    Returns
    -------
    dict
        ``plant``, ``real_time_factor``, ``adapter_share``, ``engine_s``.
    """
    return {
        "plant": "mujoco",
        "real_time_factor": timing.real_time_factor,
        "adapter_share": timing.adapter_share,
        "engine_s": timing.engine_s,
    }


def write_mujoco_files(
    directory: Path,
    scenario: Scenario,
    results: Mapping[str, SimulationResult],
    timings: Mapping[str, LoopTiming],
) -> None:
    """``model.xml``, ``mujoco.json`` and ``animation_<label>.gif`` of each run.

    Parameters
    ----------
    directory : pathlib.Path
        Existing (temporary) result folder.
    scenario : Scenario
        The scenario run.
    results : Mapping[str, SimulationResult]
        Label → run on MuJoCo.
    timings : Mapping[str, LoopTiming]
        Label → its timing.
    """
    (directory / "model.xml").write_text(scenario_mjcf(scenario))
    description = scenario_description(scenario)
    record = {
        "plant": "mujoco",
        "contact": scenario.section("contact"),
        "runs": {label: mujoco_record(t) for label, t in timings.items()},
        "not_reproduced": list(description.not_reproduced),
    }
    (directory / "mujoco.json").write_text(dumps_json(record, indent=2) + "\n")
    vehicle = scenario.vehicle
    outline = vehicle.outline(scenario.values["vehicle"]) if vehicle.outline else None
    for label, result in results.items():
        frames = min(FRAMES, max(2, round(float(result.time[-1]) / FRAME_EVERY_S) + 1))
        write_animation(
            directory / f"animation_{label.lower()}.gif",
            {label: result},
            outline,
            vehicle.position,
            title=f"{scenario.name} {label} on MuJoCo",
            frames=frames,
        )
