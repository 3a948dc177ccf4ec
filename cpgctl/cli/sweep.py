"""``cpgctl sweep run SWEEP.yaml`` and ``cpgctl sweep report DIR`` (added to the CLI by ``cli.py``).

Thin as the rest of the CLI: a user mistake is one line on stderr and exit 2; Ctrl-C
or SIGTERM stops the sweep cleanly (exit 130) with its table written; a sweep in which some point
failed (an error, not a divergence) exits 1 after writing the table.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from cpgctl.cli.errors import PHYSICS_HELP, check_physics, fail, one_line_errors

sweep_app = typer.Typer(help="Parameter studies over config values and seeds, on Dask distributed.",
                        no_args_is_help=True, rich_markup_mode=None)


def study_errors() -> tuple[type[BaseException], ...]:
    """The errors of a study on Dask (``sweep run``, ``reproduce``) that are one line for the user."""
    from cpgctl.studies.sweep import SweepError

    return (SweepError,)


_user_errors = one_line_errors("sweep interrupted; the table holds the points done, the others are marked "
                               "'interrupted' (run the same command again to resume)", study_errors)


@sweep_app.command("run")
@_user_errors
def run(
    sweep: str = typer.Argument(..., help="Sweep file: a YAML path or a shipped name (configs/sweep/)."),
    out: Optional[Path] = typer.Option(None, help="Sweep folder (default results/sweep/<sweep name>)."),
    scheduler: Optional[str] = typer.Option(None, help="An existing Dask scheduler, tcp://HOST:PORT "
                                            "(default: a local cluster on this machine's cores)."),
    workers: Optional[int] = typer.Option(None, help="Worker processes of the local cluster (default: one per core)."),
    log: str = typer.Option("summary", "--log", help="Log level of the runs made: full, compact or summary "
                            "(docs: guide/logs.md; the table is the same at every level)."),
    force: bool = typer.Option(False, "--force", help="Run a changed sweep file into the folder of another sweep: "
                               "its table is replaced, its run folders are reused."),
    physics: str = typer.Option("mujoco", "--physics", help=PHYSICS_HELP + " On warp a worker trains the runs that "
                                "share a robot model as one Warp batch."),
) -> None:
    """Train and evaluate every point of SWEEP; write DIR/results.parquet and DIR/results.csv."""
    from cpgctl.store.schema import LEVELS
    from cpgctl.studies.sweep import check_folder, load_sweep, point_counts, run_sweep

    if log not in LEVELS:
        fail(f"--log: must be one of {', '.join(LEVELS)}, got '{log}'")
    check_physics(physics)
    if workers is not None and workers < 1:
        fail(f"--workers: must be >= 1, got {workers}")
    if workers is not None and scheduler is not None:
        fail("--workers: sizes the local cluster only; with --scheduler the cluster's own workers run the points")
    spec = load_sweep(sweep)
    folder = out or Path("results/sweep") / spec.name
    check_folder(spec, folder, force)
    counts = point_counts(run_sweep(spec, folder, scheduler=scheduler, workers=workers, force=force, log=log,
                                    physics=physics))
    typer.echo(f"wrote {folder / 'results.parquet'} and results.csv: "
               + ", ".join(f"{n} {status}" for status, n in sorted(counts.items())))
    if counts.get("failed"):
        fail(f"{counts['failed']} point(s) failed; their reason is in the table's 'reason' column", 1)
    if counts.get("interrupted"):
        fail(f"{counts['interrupted']} point(s) did not finish; run the same command again to resume", 1)


@sweep_app.command("report")
@_user_errors
def report(
    folder: Path = typer.Argument(..., help="Sweep folder holding results.parquet."),
    by: list[str] = typer.Option([], "--by", help="Axis to group cells by (repeat; default: every axis that "
                                 "varies, except architecture). The first two make the heat map, the first the lines."),
    fmt: str = typer.Option("png", "--format", help="png, pdf or svg."),
) -> None:
    """Mean and 95 % bootstrap CI over seeds, and the rate of each claim of Fig. 8, per cell: DIR/report.md."""
    from cpgctl.studies.sweep_report import write_report

    if fmt not in ("png", "pdf", "svg"):
        fail(f"--format: must be png, pdf or svg, got '{fmt}'")
    typer.echo(f"wrote {write_report(folder, by=by or None, fmt=fmt)}")
