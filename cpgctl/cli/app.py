"""The command line: parses, validates, shows progress and calls the library.

A user mistake (bad config, missing run folder, existing result) prints one line and exits
with status 2; an interrupted run exits with 130 after marking its log as interrupted.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from cpgctl.cli.errors import PHYSICS_HELP, check_physics, fail, one_line, one_line_errors

app = typer.Typer(
    help="Train and evaluate the CPG-RBF sensory-motor phase controller on a MuJoCo hexapod "
    "(Neurodynamic Sensory-Motor Phase Binding for Multi-Legged Walking Robots). "
    "A command-line option beats the run file (--config), which beats the shipped defaults.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: flags show as flags, not as <bool>
)
evaluate_app = typer.Typer(
    help="Synchronisation experiments on a trained run folder: phase shift, sensory cut (Sec V-C).",
    no_args_is_help=True,
    rich_markup_mode=None,
)
app.add_typer(evaluate_app, name="evaluate")
from cpgctl.cli.sweep import study_errors, sweep_app  # noqa: E402  (its own module: parameter studies on Dask)

app.add_typer(sweep_app, name="sweep")


def _version(value: bool) -> None:
    if value:
        from cpgctl import __version__

        typer.echo(f"cpgctl {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version and exit."),
) -> None:
    """cpgctl: the CPG-RBF phase controller on a MuJoCo hexapod."""


user_errors = one_line_errors("interrupted; the log written so far is kept and marked 'interrupted'")
"""One line and a non-zero exit for every expected mistake; never a traceback."""


def shipped_names(kind: str):
    """Shell completion of an option that takes a shipped config of ``kind`` (or a path)."""

    def complete(incomplete: str) -> list[str]:
        from cpgctl.config import shipped

        return [name for name in shipped(kind) if name.startswith(incomplete)]

    return complete


# --------------------------------------------------------------------------- train
@app.command()
@user_errors
def train(
    gait: Optional[str] = typer.Option(
        None, help="Gait: tripod (default), ripple, caterpillar, or a YAML file.", autocompletion=shipped_names("gait")),
    architecture: Optional[str] = typer.Option(
        None, help="Architecture: proposed (default), self-sense, circ-sense, or a YAML file.",
        autocompletion=shipped_names("architecture")),
    robot: Optional[str] = typer.Option(
        None, help="Robot config name or YAML file (default phantomx).", autocompletion=shipped_names("robot")),
    modulation: Optional[str] = typer.Option(
        None, help="Modulation (eq. 4-6) config name or YAML file (default phantomx: its calibration).",
        autocompletion=shipped_names("modulation")),
    network: Optional[str] = typer.Option(
        None, help="Network config name or YAML file (default paper).", autocompletion=shipped_names("network")),
    config: Optional[str] = typer.Option(
        None, help="A run file: a shipped name (recommended-tripod, recommended-ripple, recommended-caterpillar) "
        "or a YAML naming or inlining gait, architecture, robot, modulation, network, training; an option given "
        "here beats it.", autocompletion=shipped_names("run")),
    seed: Optional[int] = typer.Option(None, help="Random seed, 0..2^32-1 (default 0)."),
    duration: Optional[float] = typer.Option(
        None, help="Simulated seconds, one gait period to 100000 (default 400)."),
    out: Optional[Path] = typer.Option(None, help="Run folder (default results/<gait>-<architecture>-seed<N>)."),
    force: bool = typer.Option(False, "--force", help="Replace an existing train.h5."),
    log: str = typer.Option("full", "--log", help="Log level: full, compact or summary (docs: guide/logs.md)."),
    physics: str = typer.Option("mujoco", "--physics", help=PHYSICS_HELP),
) -> None:
    """Train the phase controller in closed loop on the MuJoCo hexapod (Sec. V-B); writes DIR/train.h5."""
    from cpgctl import api

    result = api.train(gait, architecture, robot=robot, modulation=modulation, network=network, config=config,
                       seed=seed, duration=duration, out=out, force=force, log=log, physics=physics)
    if result.status != "complete":
        fail(f"run {result.status} after {result.steps} steps ({result.seconds:.1f} s); log kept at {result.path}", 1)
    typer.echo(f"wrote {result.path} ({result.status}, {result.steps} steps)")
    for line in result.lines():
        typer.echo(line)


def _check_log(log: str) -> None:
    from cpgctl.store.schema import LEVELS

    if log not in LEVELS:
        fail(f"--log: must be one of {', '.join(LEVELS)}, got '{log}'")


# --------------------------------------------------------------------------- evaluate
def _evaluate(kind: str, run_dir: Path, scenario: Optional[str], delta, t_shift, duration, force: bool,
              log: str = "full", physics: str = "mujoco") -> None:
    from cpgctl import api

    result = api.evaluate(run_dir, kind, scenario=scenario, delta=delta, t_shift=t_shift, duration=duration,
                          force=force, log=log, physics=physics)
    typer.echo(f"wrote {result.path}")
    for line in result.lines():
        typer.echo(line)


_RUN = typer.Option(..., "--run", help="Run folder holding train.h5.")
_SCEN = typer.Option(None, "--scenario", help="Scenario name or YAML file (default: the shipped one).",
                     autocompletion=shipped_names("scenario"))
_DELTA = typer.Option(None, "--delta", help="Phase shift Delta, seconds, 0 <= Delta < T (default T/4 = 0.5575).")
_TSHIFT = typer.Option(None, "--t-shift", help="Time of the shift, seconds (default 44.6).")
_DUR = typer.Option(None, "--duration", help="Run length, seconds, one gait period to 100000 (default 150).")
_FORCE = typer.Option(False, "--force", help="Replace an existing scenario log.")
_LOG = typer.Option("full", "--log", help="Log level: full, compact or summary (docs: guide/logs.md).")
_PHYSICS = typer.Option("mujoco", "--physics", help=PHYSICS_HELP)


@evaluate_app.command("phase-shift")
@user_errors
def phase_shift(run: Path = _RUN, scenario: Optional[str] = _SCEN, delta: Optional[float] = _DELTA,
                t_shift: Optional[float] = _TSHIFT, duration: Optional[float] = _DUR, force: bool = _FORCE,
                log: str = _LOG, physics: str = _PHYSICS) -> None:
    """Front legs replay the reference shifted by Delta from t_shift on; writes DIR/phase-shift.h5."""
    _evaluate("phase-shift", run, scenario, delta, t_shift, duration, force, log, physics)


@evaluate_app.command("sensory-cut")
@user_errors
def sensory_cut(run: Path = _RUN, scenario: Optional[str] = _SCEN, delta: Optional[float] = _DELTA,
                t_shift: Optional[float] = _TSHIFT, duration: Optional[float] = _DUR, force: bool = _FORCE,
                log: str = _LOG, physics: str = _PHYSICS) -> None:
    """The phase shift, and leg 6's sensors read 0 from t_shift on; writes DIR/sensory-cut.h5."""
    _evaluate("sensory-cut", run, scenario, delta, t_shift, duration, force, log, physics)


@evaluate_app.command("period-change")
@user_errors
def period_change(run: Path = _RUN, scenario: Optional[str] = _SCEN, t_shift: Optional[float] = _TSHIFT,
                  duration: Optional[float] = _DUR, force: bool = _FORCE, log: str = _LOG,
                  physics: str = _PHYSICS) -> None:
    """Front legs replay the reference time-scaled to another period from t_shift on (beyond the paper;
    shipped: period-change +10 %, period-change-faster10, -slower20, -faster20); writes DIR/<name>.h5."""
    _evaluate("period-change", run, scenario, None, t_shift, duration, force, log, physics)


_ROBUSTNESS_HELP = {
    "rough-terrain": "Walk on a height field of seeded random bumps; writes DIR/<scenario name>.h5.",
    "slope": "Walk up (angle > 0) or down a slope; writes DIR/<scenario name>.h5.",
    "leg-damage": "One leg goes limp, locks or loses part of its tibia from t_damage; writes DIR/<scenario name>.h5.",
    "sensor-noise": "Binary sensors flipped with a probability per step and/or delayed; writes DIR/<scenario name>.h5.",
    "payload": "A mass fixed to the torso; writes DIR/<scenario name>.h5.",
}


def _robustness_command(kind: str) -> None:
    """``cpgctl evaluate <kind>`` for a robustness kind (docs: guide/robustness.md): no replay, no --delta."""

    def command(run: Path = _RUN, scenario: Optional[str] = _SCEN, duration: Optional[float] = _DUR,
                force: bool = _FORCE, log: str = _LOG, physics: str = _PHYSICS) -> None:
        _evaluate(kind, run, scenario, None, None, duration, force, log, physics)

    command.__doc__ = _ROBUSTNESS_HELP[kind]
    evaluate_app.command(kind)(user_errors(command))


for _kind in _ROBUSTNESS_HELP:
    _robustness_command(_kind)


@evaluate_app.command("compare")
@user_errors
def compare(
    runs: list[Path] = typer.Argument(..., help="Run folders with scenario logs."),
    csv: Path = typer.Option(Path("results/compare.csv"), help="Where to save the table."),
) -> None:
    """Table of scenario x architecture: final error and recovery time (printed and saved as CSV)."""
    from cpgctl.engine.evaluate import compare_table

    if csv.is_dir():
        fail(f"--csv: {csv} is a folder; give a file name such as {csv / 'compare.csv'}")
    table = compare_table(runs)
    try:
        csv.parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(csv, index=False)
    except OSError as err:
        fail(f"--csv: cannot write {csv} ({err.strerror})")
    typer.echo(table.to_string(index=False))
    typer.echo(f"wrote {csv}")


# --------------------------------------------------------------------------- export
@app.command()
@user_errors
def export(
    run: Path = typer.Argument(..., help="Run folder holding the logs (train.h5, reference.h5, scenario logs)."),
    fmt: str = typer.Option("netcdf", "--format", help="netcdf (one .nc per log), parquet or csv (one table per "
                                                        "row dimension, time and weight_time, and the attributes as JSON)."),
    out: Optional[Path] = typer.Option(None, help="Folder to write into (default RUN/export)."),
    name: list[str] = typer.Option([], "--name", help="A log to export by name: train, reference, a scenario name "
                                                      "(repeat; default: every complete log)."),
    force: bool = typer.Option(False, "--force", help="Replace files already there."),
) -> None:
    """Write a run folder's logs as labelled arrays for tools that do not read HDF5 (netCDF, Parquet, CSV)."""
    from cpgctl import api

    for path in api.export(run, out, fmt=fmt, names=name or None, force=force):
        typer.echo(f"wrote {path}")


# --------------------------------------------------------------------------- plot, reproduce, bench
@app.command()
@user_errors
def plot(
    dirs: list[Path] = typer.Argument(..., help="Run folder(s); figures comparing runs take several. Or a sweep "
                                                "folder / its results table (.parquet, .csv): Fig. 10, 11 or 12."),
    figure: list[str] = typer.Option([], "--figure", help="Figure(s) to draw: 1 to 9 from run folders (default all), "
                                                          "10 (synchronisation), 11 (robustness) or 12 (frequency "
                                                          "adaptation) from a sweep folder or table."),
    fmt: str = typer.Option("png", "--format", help="png, pdf or svg."),
    video: bool = typer.Option(False, "--video", help="Also write an MP4 of the walk."),
    train: list[Path] = typer.Option([], "--train", help="Fig. 12: a training (run folder or train.h5) for omega "
                                                         "over a training (repeat; default: found in the sweep)."),
    scenario_log: Optional[Path] = typer.Option(None, "--scenario-log", help="Fig. 12: a period-change log for "
                                                "omega over a scenario (default: found in the sweep)."),
) -> None:
    """Draw the paper's figures from the logs in DIR (never simulates) into DIR/figures/; from a sweep
    folder or table, Fig. 10 (a synchronisation study), 11 (a robustness study) or 12 (a frequency study)
    into figures/ beside the table."""
    from cpgctl.figures import plot as draw

    if fmt not in ("png", "pdf", "svg"):
        fail(f"--format: must be png, pdf or svg, got '{fmt}'")
    for path in draw(dirs, figure, fmt=fmt, video=video, train=train, scenario_log=scenario_log):
        typer.echo(f"wrote {path}")


@app.command()
@one_line_errors("interrupted; the log written so far is kept and marked 'interrupted'", study_errors)
def reproduce(
    out: Path = typer.Option(Path("results/reproduce"), help="Folder for all runs, figures and report.md."),
    seeds: int = typer.Option(1, help="Number of seeds (0..N-1)."),
    duration: Optional[float] = typer.Option(None, help="Training seconds (default 400)."),
    eval_duration: Optional[float] = typer.Option(None, help="Scenario seconds (default 150)."),
    jobs: int = typer.Option(2, help="Worker processes of the local cluster."),
    force: bool = typer.Option(False, "--force", help="Redo work whose result is already there."),
    log: str = typer.Option("summary", "--log", help="Log level of seeds 1.. (seed 0, whose figures are drawn: full)."),
    extra_seeds: Optional[int] = typer.Option(
        None, "--extra-seeds", help="Seeds (0..N-1) of the sections beyond the paper: 600 s and robustness scenarios, "
                                    "gait designs, recommended controller (default: --seeds, at most 5)."),
    physics: str = typer.Option("mujoco", "--physics", help=PHYSICS_HELP),
    scheduler: Optional[str] = typer.Option(None, help="An existing Dask scheduler, tcp://HOST:PORT, whose workers "
                                            "see --out (default: a local cluster of --jobs processes)."),
) -> None:
    """Train every gait and architecture, run both scenarios, draw every figure, write report.md."""
    from cpgctl.config import PAPER_SCENARIOS, check_scenario, load_run
    from cpgctl.engine.evaluate import resolve_scenario
    from cpgctl.studies.reproduce import reproduce as run_reproduce, short_t_shift

    if not 1 <= seeds <= 1000:
        fail(f"--seeds: must be between 1 and 1000, got {seeds}")
    if jobs < 1:
        fail(f"--jobs: must be >= 1, got {jobs}")
    if extra_seeds is not None and not 1 <= extra_seeds <= seeds:
        fail(f"--extra-seeds: must be between 1 and --seeds ({seeds}), got {extra_seeds}")
    _check_log(log)
    check_physics(physics)
    run = load_run(duration=duration)  # every option is checked before any work starts
    for kind in PAPER_SCENARIOS:
        check_scenario(resolve_scenario(kind, duration=eval_duration, t_shift=short_t_shift(eval_duration)), run)
    try:
        report = run_reproduce(out, seeds=seeds, duration=duration, eval_duration=eval_duration, jobs=jobs,
                               force=force, log=log, extra=extra_seeds, physics=physics, scheduler=scheduler)
    except OSError as err:  # the output folder deleted or made read-only under the run: one line, no traceback
        fail(f"{err.filename or out}: {err.strerror or err} (was {out} deleted or made read-only?); stopped")
    typer.echo(f"wrote {report}")


@app.command()
@user_errors
def bench(
    duration: float = typer.Option(400.0, help="Simulated seconds of each timed training (default: a full training)."),
    batch: int = typer.Option(16, help="Trainings of the batched measurement."),
    log: str = typer.Option("full", "--log", help="Log level of the timed trainings."),
    physics: str = typer.Option("mujoco", "--physics", help=PHYSICS_HELP + " With warp: trainings per hour on "
                                "MuJoCo Warp and on MuJoCo C in the same run, for batches of 16 up to --batch "
                                "(use a short --duration on a CPU)."),
) -> None:
    """Wall time of trainings (one, and a batch on all cores) against the bare physics of the same motions;
    with --physics warp, trainings per hour on MuJoCo Warp against MuJoCo C."""
    from cpgctl.studies.bench import run_bench, run_warp_bench

    _check_log(log)
    check_physics(physics)
    if batch < 1:
        fail(f"--batch: must be >= 1, got {batch}")
    bench_ = run_warp_bench if physics == "warp" else run_bench
    for line in bench_(duration, batch=batch, log=log, note=lambda m: typer.echo(m, err=True)):
        typer.echo(line)


def main() -> None:
    """The console script and ``python -m cpgctl``: Typer's app, except that a usage mistake (an
    unknown option, a value of the wrong type) is one line too, like every other mistake."""
    from typer.exceptions import TyperException  # the base of Click's UsageError (Typer's copy)

    try:
        code = app(prog_name="cpgctl", standalone_mode=False)
    except TyperException as err:
        message, ctx = err.format_message(), getattr(err, "ctx", None)
        if message.startswith("Usage:"):  # a command without arguments: its help (no_args_is_help)
            typer.echo(message, err=True)
        else:
            hint = f" (see {ctx.command_path} --help)" if ctx is not None else ""
            typer.echo(f"error: {one_line(message)}{hint}", err=True)
        sys.exit(getattr(err, "exit_code", 2))
    except typer.Abort:
        typer.echo("error: aborted", err=True)
        sys.exit(1)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    main()
