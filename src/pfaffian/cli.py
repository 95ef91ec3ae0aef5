"""The ``pfaffian`` command line.

Results (tables, ``--json``) go to stdout, diagnostics and progress to stderr. Exit status:
0 on success, 2 on bad input (one line on stderr naming the field), 1 when a run fails
(divergence, singular matrix, a failed assumption with ``--require-assumptions``), 130 on
Ctrl-C (see :mod:`pfaffian.console`). Result folders are checked before any work and never
replace a user's files (:mod:`pfaffian.folders`).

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
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, NoReturn

from pfaffian import __version__
from pfaffian.console import INTERRUPTED_STATUS, argument_parser, exit_program, run_command
from pfaffian.console import say as _say
from pfaffian.errors import ValidationError
from pfaffian.folders import check_output_folder

Command = Callable[[argparse.Namespace], int]


def _json(value: Any) -> str:
    from pfaffian.files import dumps_json

    return dumps_json(value)


def _output_folder(args: argparse.Namespace, resume: bool = False) -> Path | None:
    """Check ``--out`` before any work is done (:func:`pfaffian.folders.check_output_folder`)."""
    if args.out is None:
        return None
    overwrite = getattr(args, "overwrite", False)
    return check_output_folder(
        args.out, args.command, overwrite=overwrite, resume=resume, field="--out"
    )


def _required_output_folder(args: argparse.Namespace, resume: bool = False) -> Path:
    """:func:`_output_folder` of a command whose ``--out`` argparse requires."""
    folder = _output_folder(args, resume)
    if folder is None:
        raise ValidationError("--out", "is missing", "a folder path")
    return folder


def _check_assumptions(args: argparse.Namespace, metrics: Mapping[str, Any]) -> bool:
    """Warn (one line each) about failed Assumptions 9/11; whether the command may pass."""
    failed = False
    for label, metric in metrics.items():
        for line in metric.assumption_warnings():
            _say(f"pfaffian: warning: {label}: {line} (Theorem 1 does not apply)")
            failed = True
    return not (failed and args.require_assumptions)


def _status(passed: bool) -> int:
    """Exit status after the results are out: 1 if an assumption failed under --require."""
    if not passed:
        _say("pfaffian: error: an assumption of Theorem 1 failed (--require-assumptions)")
    return 0 if passed else 1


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


# --------------------------------------------------------------------------- validate
def _validate(args: argparse.Namespace) -> int:
    from pfaffian.benchmarks import run_benchmarks

    results = run_benchmarks(args.names, args.speeds)
    if args.json:
        records = {r.name: r.to_dict() for r in results}
        print(_json(records[results[0].name] if len(results) == 1 else records))
    else:
        for result in results:
            status = "pass" if result.passed else "FAIL"
            print(f"{result.name}: {status} (tolerance {result.tolerance:g}; {result.reference})")
            for quantity, error in result.errors.items():
                print(f"  {quantity:<48} max |error| = {error:.3g}")
    return 0 if all(r.passed for r in results) else 1


# --------------------------------------------------------------------------- analyze
def _analyze(args: argparse.Namespace) -> int:
    from pfaffian.analysis import analysis_report
    from pfaffian.analysis.report import SINGULAR_F
    from pfaffian.models.vehicle import module_search_path, vehicle_by_name
    from pfaffian.plotting.analysis_table import analysis_table

    with module_search_path(os.getcwd()):  # a vehicle module of the user's, next to them
        vehicle = vehicle_by_name(args.model)
    _say(f"analyze {args.model}: deriving the reduced equations")
    reduced = vehicle.reduce(vehicle.default_parameters())
    report = analysis_report(
        reduced,
        samples=args.samples,
        seed=args.seed,
        progress=lambda stage: _say(f"analyze {args.model}: {stage}"),
    )
    if report["det_F"] == "0":
        _say(f"pfaffian: warning: {SINGULAR_F}: this output cannot be tracked")
    print(_json(report) if args.json else analysis_table(report))
    return 0


# --------------------------------------------------------------------------- simulate
def _simulate(args: argparse.Namespace) -> int:
    started = time.perf_counter()
    # at once, on a terminal: the imports below and a first run's derivation take a while;
    # a transient line (erased by the next), so that bad input still gives one line only
    transient = sys.stderr.isatty()
    if transient:
        sys.stderr.write(f"simulate {args.scenario}: loading the model\r")
        sys.stderr.flush()
    from pfaffian.experiments.case import build_case, run_case
    from pfaffian.folders import atomic_directory

    scenario = _load(args)
    out = _output_folder(args)
    if out is None and (args.report or args.animation):
        raise ValidationError("--report", "needs --out (a result folder)", "--out FOLDER")
    if transient:
        sys.stderr.write("\r\033[K")
    if args.plant == "mujoco":
        return _simulate_mujoco(args, scenario, out)
    case = build_case(scenario, args.controller)
    settings = case.settings
    if case.feasibility is not None and not case.feasibility.feasible:
        contact = scenario.values["contact"]
        _say(case.feasibility.warning(contact["friction_coefficient"], contact["gravity_mps2"]))
    _say(
        f"{scenario.name}: {args.controller.upper()}, {settings.steps} steps of "
        f"{settings.dt_s} s ({args.engine})"
    )
    progress = _progress_bar(case.settings.steps)
    options = {"overwrite": args.overwrite, "arguments": args.arguments, "field": "--out"}
    slip = scenario.values["contact"]["model"] == "slip"  # the slip loop runs in memory
    if args.engine == "compiled" and not slip:  # streamed: memory independent of the horizon
        metrics = _simulate_streamed(args, case, out, options, progress)
    else:
        result, metrics = run_case(case, args.engine, progress)
        if out is not None:
            from pfaffian.plotting.comparison import write_run

            with atomic_directory(out, args.command, **options) as work:
                write_run(work, args.controller, result, metrics)
    _say(f"loop {metrics.wall_s:.3f} s, whole command {time.perf_counter() - started:.2f} s")
    if out is not None:
        _say(f"wrote {out}")
    passed = _check_assumptions(args, {args.controller.upper(): metrics})
    _present(args, out)
    if args.json:
        print(_json(metrics.report()))
    else:
        from pfaffian.plotting.tables import metrics_table

        print(metrics_table({args.controller.upper(): metrics}))
    return _status(passed)


def _simulate_streamed(
    args: argparse.Namespace,
    case: Any,
    out: Path | None,
    options: dict[str, Any],
    progress: Callable[[int, int], None] | None,
) -> Any:
    """Run a case in the compiled loop, streaming its files into the result folder."""
    from pfaffian.experiments.case import result_layout, stream_case
    from pfaffian.folders import atomic_directory
    from pfaffian.sim.result import ResultWriter, run_files

    if out is None:
        return stream_case(case, None, progress)[0]
    with atomic_directory(out, args.command, **options) as work:
        netcdf, csv, metrics_file = run_files(work, args.controller)
        names, units = result_layout(case)
        csv_file = None if args.no_csv else csv
        with ResultWriter(names, units, netcdf=netcdf, csv=csv_file) as writer:
            metrics, attributes = stream_case(case, writer, progress)
            writer.attributes.update(attributes)
        metrics_file.write_text(metrics.to_json() + "\n")
    return metrics


def _simulate_mujoco(args: argparse.Namespace, scenario: Any, out: Path | None) -> int:
    from pfaffian.experiments.case import build_case
    from pfaffian.experiments.mujoco_case import run_mujoco_case
    from pfaffian.folders import atomic_directory
    from pfaffian.plotting.comparison import write_run
    from pfaffian.plotting.mujoco import mujoco_record, write_mujoco_files

    case = build_case(scenario, args.controller)
    _say(f"{scenario.name}: {args.controller.upper()} on MuJoCo, {case.settings.steps} steps")
    result, metrics, timing = run_mujoco_case(case)
    _say(f"loop {timing.wall_s:.2f} s, real-time factor {timing.real_time_factor:.2f}")
    label = args.controller.upper()
    passed = _check_assumptions(args, {label: metrics})
    if out is not None:
        options = {"overwrite": args.overwrite, "arguments": args.arguments, "field": "--out"}
        with atomic_directory(out, args.command, **options) as work:
            write_run(work, args.controller, result, metrics)
            write_mujoco_files(work, scenario, {label: result}, {label: timing})
        _say(f"wrote {out}")
    _present(args, out)
    record = {**metrics.report(), **mujoco_record(timing)}
    if args.json:
        print(_json(record))
    else:
        for key in ("max_position_error_m", "rms_position_error_m", "real_time_factor"):
            print(f"  {key} = {record[key]}")
    return _status(passed)


def _progress_bar(steps: int) -> Callable[[int, int], None] | None:
    if not sys.stderr.isatty():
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
    out = _required_output_folder(args)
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
            progress=lambda _label, steps: (
                _progress_bar(steps) if args.engine == "reference" else None
            ),
            report=_say,
        )
    passed = _check_assumptions(args, comparison.metrics)
    table = write_comparison(comparison, out, args.overwrite, args.arguments, extra)
    _say(f"wrote {out} in {time.perf_counter() - started:.1f} s")
    _present(args, out)
    if args.json:
        metrics = comparison.metrics.items()
        print(_json({label: {**m.report(), **records.get(label, {})} for label, m in metrics}))
    else:
        print(table)
    return _status(passed)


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
    from pfaffian.experiments.cluster import check_workers
    from pfaffian.experiments.sweep import SweepInterrupted, run_sweep
    from pfaffian.experiments.sweep_batches import check_batch_size
    from pfaffian.folders import remove_manifest, write_manifest, written_files

    check_workers(args.workers, local=args.scheduler is None, field="--workers")
    check_batch_size(args.batch_size, field="--batch-size")
    _adopt_earlier_sweep(args.out)
    out = _required_output_folder(args, resume=True)
    created = not out.exists()
    out.mkdir(exist_ok=True)
    write_manifest(out, "sweep", written_files(out), args.arguments)
    try:
        summary = run_sweep(
            args.spec,
            out,
            scheduler=args.scheduler,
            workers=args.workers,
            progress=sys.stderr.isatty(),
            batch_size=args.batch_size,
            report=_say,
        )
    except ValidationError:
        if created and not written_files(out):  # a bad spec: leave no empty sweep folder
            remove_manifest(out)
            out.rmdir()
        raise
    except SweepInterrupted as interrupted:
        write_manifest(out, "sweep", written_files(out), args.arguments)
        _say(f"pfaffian: {interrupted}")
        return INTERRUPTED_STATUS
    from pfaffian.plotting.sweep import sweep_report  # matplotlib, pandas: after the run

    figures = sweep_report(out)
    write_manifest(out, "sweep", written_files(out), args.arguments)
    _say(summary.describe())
    _say(f"wrote {out} ({len(figures)} figure files)")
    _present(args, out)
    if args.json:
        print(_json({**summary.to_dict(), "figures": [str(p) for p in figures]}))
    if not summary.complete:
        first = f" ({summary.errors[0]})" if summary.errors else ""
        _say(
            f"pfaffian: error: {summary.not_run} cases not run{first}; "
            f"{sum(summary.status_counts.values())} cases stored; rerun to resume"
        )
    return 0 if summary.complete else 1


def _adopt_earlier_sweep(value: str) -> None:
    """Give a manifest to a sweep folder written before folders had one (exactly its layout)."""
    from pfaffian.experiments.sweep_store import is_earlier_sweep_folder
    from pfaffian.folders import protected_folders, write_manifest, written_files

    folder = Path(value).expanduser()
    resolved = folder.resolve()
    protected = any(resolved == p or resolved in p.parents for p in protected_folders())
    if not protected and is_earlier_sweep_folder(folder):
        write_manifest(folder, "sweep", written_files(folder))
        _say(f"pfaffian: {folder} is a sweep folder of an earlier pfaffian (no manifest): adopted")


def _sweep_report(args: argparse.Namespace) -> int:
    from pfaffian.folders import read_manifest, write_manifest, written_files
    from pfaffian.plotting.sweep import sweep_report

    _adopt_earlier_sweep(args.directory)
    folder = check_output_folder(args.directory, "sweep", resume=True, field="directory")
    if not (folder / "cases.parquet").exists():
        raise ValidationError("directory", f"{folder} holds no cases.parquet", "a sweep folder")
    arguments = (read_manifest(folder) or {}).get("arguments")
    written = sweep_report(folder)
    write_manifest(folder, "sweep", written_files(folder), arguments)
    for path in written:
        print(path)
    return 0


# --------------------------------------------------------------------------- report
def _report(args: argparse.Namespace) -> int:
    from pfaffian.folders import read_manifest

    folder = Path(args.directory).expanduser()
    if not folder.is_dir() or read_manifest(folder) is None:
        raise ValidationError(
            "directory", f"{args.directory} is not a result folder of pfaffian (no manifest)",
            "a folder written by simulate --out, compare or sweep",
        )  # fmt: skip
    args.report = True
    _present(args, folder)
    return 0


def _present(args: argparse.Namespace, out: Path | None) -> None:
    """``--report`` and ``--animation``: the page and the film of a written result folder."""
    if out is None:
        return
    if getattr(args, "report", False):
        from pfaffian.report import write_report

        _say(f"wrote {write_report(out)}")
    if getattr(args, "animation", None):
        from pfaffian.report.animation import write_animation

        _say(f"wrote {write_animation(out, args.animation)}")


def _presentation_flags(parser: argparse.ArgumentParser, animation: bool = True) -> None:
    parser.add_argument(
        "--report", action="store_true", help="also write OUT/report.html (interactive page)"
    )
    if animation:
        parser.add_argument(
            "--animation",
            choices=("gif", "mp4"),
            help="also write OUT/animation.gif or .mp4 (top view; mp4 needs ffmpeg)",
        )


# --------------------------------------------------------------------------- parser
class _VehicleArgument(argparse.Action):
    """A vehicle name, whose help lists the shipped vehicles only when it is shown (the list
    imports every vehicle model: sympy and more, seconds before the first line of output)."""

    @property
    def help(self) -> str:
        from pfaffian.models import VEHICLE_NAMES

        return (
            f"a shipped vehicle ({', '.join(VEHICLE_NAMES)}) or module:attribute of your own "
            "Vehicle (the module is looked up from the current folder)"
        )

    @help.setter
    def help(self, value: object) -> None:
        """The help is computed (see the getter)."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        setattr(namespace, self.dest, values)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``pfaffian`` command.

    Returns
    -------
    argparse.ArgumentParser
        Parser with one sub-parser per subcommand.
    """
    parser = argument_parser(
        prog="pfaffian",
        description="Robust optimal output-tracking control of constrained mechanical systems.",
        epilog="Run 'pfaffian COMMAND --help' for the options and examples of a command.",
    )
    parser.add_argument("--version", action="version", version=f"pfaffian {__version__}")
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

    analyze = commands.add_parser(
        "analyze",
        help="control analysis of a model (Sec. III)",
        description="Reachability, feedback linearizability, input-output linearization, "
        "observability and zero dynamics of a model. Example: pfaffian analyze rover --json",
    )
    analyze.add_argument("model", action=_VehicleArgument)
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
            sub.add_argument(
                "--no-csv",
                action="store_true",
                help="compiled engine: write the time series as netCDF only (a long run's "
                "CSV text is large and slow to write; the netCDF file holds the same numbers)",
            )
        else:
            sub.add_argument(
                "--out", required=True, help="folder for the outputs (written atomically)"
            )
        sub.add_argument(
            "--overwrite",
            action="store_true",
            help="also replace an earlier result of another pfaffian command in --out",
        )
        sub.add_argument(
            "--require-assumptions",
            action="store_true",
            help="exit 1 when Assumption 9 or 11 fails somewhere in a run",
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
        _presentation_flags(sub)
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
    _presentation_flags(sweep, animation=False)
    sweep.set_defaults(handler=_sweep)

    validate = commands.add_parser(
        "validate",
        help="run the textbook benchmarks and print their agreement with published values",
        description="Rolling disk, Chaplygin sleigh and the Whipple bicycle through the core. "
        "Example: pfaffian validate whipple --speeds 3 4.6 --json",
    )
    validate.add_argument(
        "names", nargs="*", help="rolling_disk, chaplygin_sleigh, whipple (default: all)"
    )
    validate.add_argument(
        "--speeds", type=float, nargs="+", help="bicycle forward speeds, m/s (default 0-10)"
    )
    validate.add_argument("--json", action="store_true", help="JSON on stdout")
    validate.set_defaults(handler=_validate)
    page = commands.add_parser(
        "report",
        help="write DIR/report.html: an interactive page of a result folder",
        description="One self-contained page (works offline) of a simulate, compare or sweep "
        "folder: animated top view, linked plots, metrics, scenario. Example: "
        "pfaffian report results/paper --animation gif",
    )
    page.add_argument("directory", help="a folder written by simulate --out, compare or sweep")
    page.add_argument(
        "--animation", choices=("gif", "mp4"), help="also write DIR/animation.gif or .mp4"
    )
    page.set_defaults(handler=_report)

    report = commands.add_parser(
        "sweep-report",
        help="redraw a sweep's summary and figures from its stored table",
        description="Example: pfaffian sweep-report results/sweep-demo",
    )
    report.add_argument("directory", help="a sweep folder")
    report.set_defaults(handler=_sweep_report)
    return parser


#: The line printed after Ctrl-C, per command (default: ``interrupted``).
INTERRUPTED = {
    "simulate": "interrupted; no result was written, an earlier one in --out is intact",
    "compare": "interrupted; no result was written, an earlier one in --out is intact",
    "sweep": "interrupted; the stored cases are kept, rerun the same command to resume",
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 on success, 2 on bad input, 1 on a failed run, 130 on Ctrl-C
        (:mod:`pfaffian.console`).
    """
    arguments = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(arguments)
    except SystemExit as done:  # --help, --version, or an argument error (two lines)
        return done.code if isinstance(done.code, int) else 0
    args.arguments = arguments
    handler: Command = args.handler
    return run_command(handler, args, INTERRUPTED.get(args.command, "interrupted"))


def entry() -> NoReturn:
    """The ``pfaffian`` executable: :func:`main` on ``sys.argv``, then exit with its status.

    Raises
    ------
    SystemExit
        Always, with the status of :func:`main` (after Ctrl-C the process ends directly with
        130: :func:`pfaffian.console.exit_program`).
    """
    exit_program(main())


if __name__ == "__main__":  # pragma: no cover
    entry()
