"""The ``pfaffian`` command line.

Human output and progress go to stderr, machine-readable output (``--json``) to stdout.
Exit status: 0 on success, 2 on bad input (one line on stderr naming the field), 1 when a
run fails (divergence, singular matrix).

Examples::

    pfaffian compare scenarios/paper.toml --out results/paper
    pfaffian simulate scenarios/paper.toml --controller ors --json
    pfaffian gains --kv 1 1 --ke 1 1 --tf 10 --json
    pfaffian analyze rover --json
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from pfaffian.errors import PfaffianError, ValidationError

Command = Callable[[argparse.Namespace], int]


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _json(value: Any) -> str:
    from pfaffian.files import dumps_json

    return dumps_json(value)


def _output_folder(value: str | None) -> Path | None:
    """Check ``--out`` before any work is done: a creatable folder, not a file, not '.'."""
    if value is None:
        return None
    if not value.strip():
        raise ValidationError("out", "is empty", "a folder path")
    path = Path(value).expanduser().resolve()
    if path == Path.cwd().resolve() or path == path.parent:
        raise ValidationError("out", f"{value!r} is the current or root folder", "a sub-folder")
    if path.exists() and not path.is_dir():
        raise ValidationError("out", f"{value} exists and is not a folder", "a folder path")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValidationError(
            "out", f"cannot create {path.parent} ({error.strerror})", "a writable location"
        ) from None
    if not os.access(path.parent, os.W_OK):
        raise ValidationError("out", f"{path.parent} is not writable", "a writable location")
    return path


# --------------------------------------------------------------------------- demo
def _demo(args: argparse.Namespace) -> int:
    import sympy as sp

    from pfaffian.models.differential_drive import differential_drive

    reduced = differential_drive()
    classification = reduced.verify()
    _say("Differential-drive robot, q̂ = [x, y, θ, φ_L, φ_R]")
    print(classification.summary())
    print(f"\nη = {list(reduced.quasi_velocities)}")
    for name in ("N", "M_r", "C_r", "B_r"):
        matrix = getattr(reduced, name).applyfunc(sp.simplify)
        print(f"\n{name} =")
        print(sp.pretty(matrix, use_unicode=True))
    return 0


# --------------------------------------------------------------------------- gains
def _gains(args: argparse.Namespace) -> int:
    import numpy as np

    from pfaffian.control import OptimalSlidingManifold

    if len(args.kv) != len(args.ke):
        raise ValidationError(
            "--ke", f"has {len(args.ke)} values, --kv {len(args.kv)}", "equal lengths"
        )
    manifold = OptimalSlidingManifold(np.diag(args.kv), np.diag(args.ke), args.tf)
    record = {
        "K_I": manifold.K_I.tolist(),
        "K_p": manifold.K_p.tolist(),
        "K_d": manifold.K_d.tolist(),
        "det_BLf12": float(manifold.det_BLf12),
        "cond_BLf12": float(manifold.cond_BLf12),
        "closed_loop_poles": [
            [float(z.real), float(z.imag)] for z in np.linalg.eigvals(manifold.closed_loop_matrix())
        ],
        "hurwitz": manifold.is_hurwitz(),
    }
    if args.json:
        print(_json(record))
    else:
        diag = lambda m: ", ".join(f"{m[i][i]:.6g}" for i in range(len(m)))  # noqa: E731
        print(f"K_I = diag({diag(record['K_I'])})")
        print(f"K_p = diag({diag(record['K_p'])})")
        print(f"K_d = diag({diag(record['K_d'])})")
        print(f"det(B_Lf12) = {record['det_BLf12']:.6g}, cond = {record['cond_BLf12']:.4g}")
    return 0


# --------------------------------------------------------------------------- analyze
def _analyze(args: argparse.Namespace) -> int:
    from pfaffian.analysis import analysis_report
    from pfaffian.models.vehicle import vehicle_by_name

    if ":" in args.model and os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())  # a vehicle module of the user's, next to them
    vehicle = vehicle_by_name(args.model)
    reduced = vehicle.reduce(vehicle.default_parameters())
    report = analysis_report(reduced, samples=args.samples, seed=args.seed)
    if args.json:
        print(_json(report))
    else:
        for key, value in report.items():
            print(f"{key}: {value}")
    return 0


# --------------------------------------------------------------------------- simulate
def _simulate(args: argparse.Namespace) -> int:
    from pfaffian.experiments.case import build_case, run_case
    from pfaffian.experiments.outputs import atomic_directory

    scenario = _load(args)
    out = _output_folder(args.out)
    if args.plant == "mujoco":
        return _simulate_mujoco(args, scenario, out)
    started = time.perf_counter()
    case = build_case(scenario, args.controller)
    settings = case.settings
    _say(
        f"{scenario.name}: {args.controller.upper()}, {settings.steps} steps of "
        f"{settings.dt_s} s ({args.engine})"
    )
    result, metrics = run_case(case, args.engine, _progress_bar(case.settings.steps, args.engine))
    _say(f"loop {metrics.wall_s:.3f} s, whole command {time.perf_counter() - started:.2f} s")
    if out is not None:
        from pfaffian.plotting.comparison import write_run

        with atomic_directory(out) as work:
            write_run(work, args.controller, result, metrics)
        _say(f"wrote {out}")
    if args.json:
        print(_json(metrics.to_dict()))
    else:
        for key in (
            "max_position_error_m",
            "rms_position_error_m",
            "max_output_error_m",
            "chattering_Nm",
        ):
            _say(f"  {key} = {getattr(metrics, key)}")
    return 0


def _simulate_mujoco(args: argparse.Namespace, scenario: Any, out: Path | None) -> int:
    from pfaffian.experiments.case import build_case
    from pfaffian.experiments.mujoco_case import run_mujoco_case
    from pfaffian.experiments.outputs import atomic_directory
    from pfaffian.plotting.comparison import write_run
    from pfaffian.plotting.mujoco import mujoco_record, write_mujoco_files

    case = build_case(scenario, args.controller)
    _say(f"{scenario.name}: {args.controller.upper()} on MuJoCo, {case.settings.steps} steps")
    result, metrics, timing = run_mujoco_case(case)
    _say(f"loop {timing.wall_s:.2f} s, real-time factor {timing.real_time_factor:.2f}")
    if out is not None:
        with atomic_directory(out) as work:
            write_run(work, args.controller, result, metrics)
            label = args.controller.upper()
            write_mujoco_files(work, scenario, {label: result}, {label: timing})
        _say(f"wrote {out}")
    record = {**metrics.to_dict(), **mujoco_record(timing)}
    if args.json:
        print(_json(record))
    else:
        for key in ("max_position_error_m", "rms_position_error_m", "real_time_factor"):
            _say(f"  {key} = {record[key]}")
    return 0


def _progress_bar(steps: int, engine: str) -> Callable[[int, int], None] | None:
    if engine != "reference" or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    bar = tqdm(total=steps, unit="step", file=sys.stderr, leave=False)

    def update(step: int, total: int) -> None:
        bar.update(step - bar.n)
        if step >= total - max(total // 100, 1):
            bar.close()

    return update


def _load(args: argparse.Namespace) -> Any:
    from pfaffian.experiments.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if getattr(args, "duration", None) is not None:
        scenario = scenario.with_changes({"simulation": {"duration_s": args.duration}})
    return scenario


# --------------------------------------------------------------------------- compare
def _compare(args: argparse.Namespace) -> int:
    from pfaffian.experiments.comparison import compare_controllers
    from pfaffian.plotting.comparison import write_comparison

    scenario = _load(args)
    out = _output_folder(args.out)
    started = time.perf_counter()
    extra, records = None, {}
    if args.plant == "mujoco":
        from pfaffian.experiments.mujoco_case import compare_on_mujoco
        from pfaffian.plotting.mujoco import mujoco_record, write_mujoco_files

        comparison, timings = compare_on_mujoco(scenario, report=_say)
        records = {label: mujoco_record(timing) for label, timing in timings.items()}
        extra = lambda work: write_mujoco_files(work, scenario, comparison.results, timings)  # noqa: E731
    else:
        comparison = compare_controllers(
            scenario,
            args.engine,
            progress=lambda _label, steps: _progress_bar(steps, args.engine),
            report=_say,
        )
    table = write_comparison(comparison, out, extra)
    _say(f"wrote {out} in {time.perf_counter() - started:.1f} s")
    if args.json:
        metrics = comparison.metrics.items()
        print(_json({label: {**m.to_dict(), **records.get(label, {})} for label, m in metrics}))
    else:
        print(table)
    return 0


# --------------------------------------------------------------------------- export-mjcf
def _export_mjcf(args: argparse.Namespace) -> int:
    from pfaffian.experiments.mujoco_case import scenario_mjcf

    text = scenario_mjcf(_load(args))
    if args.out is None:
        sys.stdout.write(text)
        return 0
    from pfaffian.files import atomic_write

    path = Path(args.out)
    if path.exists():
        raise ValidationError("out", f"{path} exists (not overwritten)", "a new file name")
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))
    _say(f"wrote {path}")
    return 0


# --------------------------------------------------------------------------- sweeps
def _sweep(args: argparse.Namespace) -> int:
    from pfaffian.experiments.sweep import run_sweep
    from pfaffian.plotting.sweep import sweep_report

    out = _output_folder(args.out)
    summary = run_sweep(
        args.spec,
        out,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=sys.stderr.isatty(),
        batch_size=args.batch_size,
    )
    figures = sweep_report(out)
    _say(summary.describe())
    _say(f"wrote {out} ({len(figures)} figure files)")
    if args.json:
        print(_json({**summary.to_dict(), "figures": [str(p) for p in figures]}))
    return 0 if summary.complete else 1


def _sweep_report(args: argparse.Namespace) -> int:
    from pfaffian.plotting.sweep import sweep_report

    folder = Path(args.directory)
    if not (folder / "cases.parquet").exists():
        raise ValidationError("directory", f"{folder} holds no cases.parquet", "a sweep folder")
    written = sweep_report(folder)
    for path in written:
        print(path)
    return 0


# --------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``pfaffian`` command.

    Returns
    -------
    argparse.ArgumentParser
        Parser with one sub-parser per subcommand.
    """
    parser = argparse.ArgumentParser(
        prog="pfaffian",
        description="Robust optimal output-tracking control of constrained mechanical systems.",
        epilog="Run 'pfaffian COMMAND --help' for the options and examples of a command.",
    )
    commands = parser.add_subparsers(dest="command", required=True)

    demo = commands.add_parser(
        "demo",
        help="classify and reduce the differential-drive example",
        description="Classify the constraints of a differential-drive robot and print its "
        "reduced equations. Example: pfaffian demo",
    )
    demo.set_defaults(handler=_demo)

    gains = commands.add_parser(
        "gains",
        help="optimal sliding-manifold gains (eqs 47-58)",
        description="Gains [K_I K_p K_d] of the finite-horizon LQR with split boundary values. "
        "Example: pfaffian gains --kv 1 1 --ke 1 1 --tf 10 --json",
    )
    gains.add_argument("--kv", type=float, nargs="+", default=[1.0, 1.0], help="diagonal of K_v")
    gains.add_argument("--ke", type=float, nargs="+", default=[1.0, 1.0], help="diagonal of K_e")
    gains.add_argument("--tf", type=float, default=10.0, help="horizon t_f, s")
    gains.add_argument("--json", action="store_true", help="JSON on stdout")
    gains.set_defaults(handler=_gains)

    from pfaffian.models import MODELS

    analyze = commands.add_parser(
        "analyze",
        help="control analysis of a model (Sec. III)",
        description="Reachability, feedback linearizability, input-output linearization, "
        "observability and zero dynamics of a model. Example: pfaffian analyze rover --json",
    )
    analyze.add_argument(
        "model",
        help=f"a shipped model ({', '.join(MODELS)}) or module:attribute of your own Vehicle "
        "(the module is looked up from the current folder)",
    )
    analyze.add_argument("--samples", type=int, default=8, help="random sample states")
    analyze.add_argument("--seed", type=int, default=0, help="seed of the sample states")
    analyze.add_argument("--json", action="store_true", help="JSON on stdout")
    analyze.set_defaults(handler=_analyze)

    for name, handler, text in (
        ("simulate", _simulate, "run one controller on a scenario"),
        ("compare", _compare, "run OPID and ORS, write figures, results and a metrics table"),
    ):
        example = f"pfaffian {name} scenarios/paper.toml"
        example += " --controller ors --json" if name == "simulate" else " --out results/paper"
        sub = commands.add_parser(
            name, help=text, description=f"{text[0].upper()}{text[1:]}. Example: {example}"
        )
        sub.add_argument("scenario", help="scenario TOML file")
        if name == "simulate":
            sub.add_argument("--controller", choices=("opid", "ors"), required=True)
            sub.add_argument("--out", help="folder for the result files (written atomically)")
        else:
            sub.add_argument(
                "--out", required=True, help="folder for the outputs (written atomically)"
            )
        sub.add_argument(
            "--engine",
            choices=("compiled", "reference"),
            default="compiled",
            help="compiled loop (default) or the plain-Python reference path",
        )
        sub.add_argument(
            "--plant",
            choices=("pfaffian", "mujoco"),
            default="pfaffian",
            help="pfaffian's own plant (default) or MuJoCo (rover and car; [contact] keys)",
        )
        sub.add_argument("--duration", type=float, help="override simulation.duration_s, s")
        sub.add_argument("--json", action="store_true", help="metrics as JSON on stdout")
        sub.set_defaults(handler=handler)
    export = commands.add_parser(
        "export-mjcf",
        help="write the MuJoCo model (MJCF) of a scenario's vehicle and ground",
        description="MJCF generated from the vehicle's parameters and [contact], to open in "
        "MuJoCo's viewer. Example: pfaffian export-mjcf scenarios/paper.toml --out rover.xml",
    )
    export.add_argument("scenario", help="scenario TOML file (rover or car)")
    export.add_argument("--out", help="file to write (never overwritten; default: stdout)")
    export.set_defaults(handler=_export_mjcf)
    sweep = commands.add_parser(
        "sweep",
        help="Monte-Carlo and parameter sweep on Dask",
        description="Run (or resume) a sweep specification on a local Dask cluster or an "
        "existing one; writes cases.parquet, a summary and figures. Example: "
        "pfaffian sweep scenarios/sweep-demo.toml --out results/sweep-demo",
    )
    sweep.add_argument("spec", help="sweep specification (TOML)")
    sweep.add_argument("--out", required=True, help="sweep folder (resumable)")
    sweep.add_argument("--scheduler", help="address of a running scheduler, tcp://host:8786")
    sweep.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    sweep.add_argument("--batch-size", type=int, help="cases per Dask task")
    sweep.add_argument("--json", action="store_true", help="summary as JSON on stdout")
    sweep.set_defaults(handler=_sweep)

    report = commands.add_parser(
        "sweep-report",
        help="redraw a sweep's summary and figures from its stored table",
        description="Example: pfaffian sweep-report results/sweep-demo",
    )
    report.add_argument("directory", help="a sweep folder")
    report.set_defaults(handler=_sweep_report)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 on success, 2 on bad input, 1 on a failed run.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Command = args.handler
    warnings.formatwarning = _one_line_warning
    try:
        return handler(args)
    except ValidationError as error:
        print(f"pfaffian: error: {error}", file=sys.stderr)
        return 2
    except PfaffianError as error:
        print(f"pfaffian: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("pfaffian: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # stdout closed early (e.g. piped into head)
        sys.stderr.close()
        return 0
    except OSError as error:  # writing results failed (disk full, permissions)
        print(
            f"pfaffian: error: {error.strerror or error}: {error.filename or ''}", file=sys.stderr
        )
        return 1


def _one_line_warning(
    message: Warning | str, category: type[Warning], *_args: object, **_kwargs: object
) -> str:
    return f"pfaffian: warning: {category.__name__}: {message}\n"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
