"""cpgctl from Python: train, evaluate, sweep, open and export runs, with the command line's configs and guarantees.

Every public name is exported from ``cpgctl`` itself (``cpgctl.train``, ``cpgctl.open_run`` ...), loaded when first
used, so ``import cpgctl`` stays light. The command line is a thin layer over these functions: a bad input raises
:class:`CpgctlError` whose message is the line the command line prints after ``error:`` (it names the option as
the command line spells it: ``--duration`` is ``duration=``); nothing is written or replaced then, and an
existing result is only replaced with ``force=True``. A run that stops (diverged, interrupted) keeps its log as
``<name>.<status>.h5`` and is returned with that status; Ctrl-C raises KeyboardInterrupt after marking the log
interrupted. ``progress=True`` shows a bar on stderr, ``False`` nothing; a callable ``progress(total, description)``
returning ``update(step)`` (with an optional ``close()``) gets the steps instead.

The simulation, Dask and numba are imported by the functions that need them (``train``, ``evaluate``, ``sweep``),
not by this module: opening and exporting runs reads HDF5 only.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Union

from cpgctl.analysis.metrics import FINAL_WINDOW
from cpgctl.analysis.summary import PAPER_OVERLAP
from cpgctl.config import ALL_SCENARIO_KINDS, ConfigError, CpgctlError, RunConfig, load_run
from cpgctl.store import runfolder
from cpgctl.store.labelled import export_paths, open_dataset, write_netcdf, write_tables
from cpgctl.store.log import LogError, read_status
from cpgctl.store.runfolder import RunExists
from cpgctl.store.schema import LEVELS
from cpgctl.store.table import read_table

__all__ = ["CpgctlError", "SCENARIO_KINDS", "EXPORT_FORMATS", "load_config", "train", "evaluate", "sweep",
           "open_run", "open_sweep", "export", "Run", "SweepFolder", "TrainResult", "ScenarioResult", "RunConfig",
           "PAPER_OVERLAP", "train_many", "roll_pitch_deg", "cpg_periods", "robustness_table", "robustness_stats",
           "robustness_controllers", "figure_11", "FINAL_WINDOW", "pose_error", "mean_last", "recovery_time",
           "synchronisation_claims", "lowest_error", "training_ok"]

# FINAL_WINDOW (public, from cpgctl.analysis.metrics): the seconds at a scenario's end over which its final pose
# error is averaged (protocol §7, 20 s).
# PAPER_OVERLAP (public, from cpgctl.analysis.summary): the paper's final overlap bounds (Sec. V-B), {kind: (low, high)}
# of the sensory, extensor and flexor RBF overlaps; a training is within them when each overlap's minimum is >= low.

SCENARIO_KINDS = ALL_SCENARIO_KINDS
"""The kinds ``evaluate`` runs: phase-shift, sensory-cut (the paper's, Sec. V-C), period-change and the
robustness kinds (rough-terrain, slope, leg-damage, sensor-noise, payload)."""
EXPORT_FORMATS = ("netcdf", "parquet", "csv")
"""What ``export`` writes: one netCDF-4 file per log, or flat tables (one per row dimension) and the attributes."""

Progress = Union[bool, Callable[[int, str], Callable[[int], None]]]
PathLike = Union[str, "os.PathLike[str]"]


# --------------------------------------------------------------------------- progress
class _Bar:
    """A progress bar over network steps (tqdm on stderr)."""

    def __init__(self, total: int, desc: str):
        from tqdm import tqdm

        self.bar = tqdm(total=total, desc=desc, unit="step", unit_scale=True, file=sys.stderr, mininterval=0.5)
        self.done = 0

    def __call__(self, t: int) -> None:
        self.bar.update(t + 1 - self.done)
        self.done = t + 1

    def close(self) -> None:
        self.bar.close()


def _factory(progress: Progress):
    if progress is True:
        return _Bar
    if progress is False or progress is None:
        return None
    if not callable(progress):
        raise ConfigError(f"progress: must be True, False or a callable (total, description), got {progress!r}")
    return progress


def _check_physics(physics: str) -> None:
    """PhysicsError (a CpgctlError, one line) for an unknown physics or a missing warp extra, before any work."""
    from cpgctl.robot.physics import label

    label(physics)


def _check_log(log: str) -> None:
    if log not in LEVELS:
        raise ConfigError(f"--log: must be one of {', '.join(LEVELS)}, got '{log}'")


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class TrainResult:
    """What :func:`train` did: the run folder, the log written (``train.h5``, or ``train.<status>.h5`` when the run
    stopped), its status (complete, diverged, interrupted, failed), the network steps and simulated seconds run,
    the training summary (``None`` unless complete) and the resolved run config."""

    folder: Path
    path: Path
    status: str
    steps: int
    seconds: float
    summary: object | None
    config: RunConfig

    @property
    def run(self) -> Run:
        """The run folder, opened (:func:`open_run`)."""
        return open_run(self.folder)

    def lines(self) -> list[str]:
        """The summary as the command line prints it (overlaps, walking, contacts; frequency adaptation)."""
        from cpgctl.analysis.summary import format_train_summary

        lines = [] if self.summary is None else list(format_train_summary(self.summary, self.config.gait.name))
        return lines + _adaptation_lines(self.path)


@dataclass(frozen=True)
class ScenarioResult:
    """What :func:`evaluate` did: the run folder, the scenario log written, its status and steps, the scenario
    summary (pose error in degrees, recovery time in seconds: ``docs/protocol.md``) and whether the folder's
    ``reference.h5`` was reused."""

    folder: Path
    path: Path
    status: str
    steps: int
    summary: object
    reference_reused: bool

    @property
    def run(self) -> Run:
        """The run folder, opened (:func:`open_run`)."""
        return open_run(self.folder)

    def lines(self) -> list[str]:
        """The summary as the command line prints it."""
        from cpgctl.engine.evaluate import format_scenario_summary

        return list(format_scenario_summary(self.summary)) + _adaptation_lines(self.path)


def _adaptation_lines(path: Path) -> list[str]:
    from cpgctl.neuro.adaptation import summary_line

    try:
        line = summary_line(runfolder.read_attrs(path))
    except LogError:
        return []
    return [] if line is None else [line]


# --------------------------------------------------------------------------- configs, train, evaluate
def load_config(gait: str | PathLike | None = None, architecture: str | PathLike | None = None, *,
                robot: str | PathLike | None = None, network: str | PathLike | None = None,
                training: str | PathLike | None = None, config: str | PathLike | None = None,
                seed: int | None = None, duration: float | None = None,
                modulation: str | PathLike | None = None) -> RunConfig:
    """The resolved run config, as ``cpgctl train`` resolves it: each part a shipped name or a YAML path, ``config``
    a run file naming or inlining the parts; an argument given beats the run file, which beats the defaults
    (tripod, proposed, phantomx, phantomx's modulation, paper). ``seed`` 0..2^32-1, ``duration`` in seconds."""
    return load_run(gait, architecture, robot, network, training, config=config, modulation=modulation, seed=seed,
                    duration=duration)


def train(gait: str | PathLike | None = None, architecture: str | PathLike | None = None, *,
          robot: str | PathLike | None = None, network: str | PathLike | None = None,
          config: str | PathLike | RunConfig | None = None, seed: int | None = None, duration: float | None = None,
          out: PathLike | None = None, force: bool = False, log: str = "full", progress: Progress = True,
          modulation: str | PathLike | None = None, physics: str = "mujoco") -> TrainResult:
    """Train the phase controller in closed loop on the hexapod (Sec. V-B) into ``out/train.h5`` (default
    ``results/<gait>-<architecture>-seed<N>``), like ``cpgctl train``. ``config``: a run file, or a RunConfig from
    :func:`load_config` (then no other part may be given). ``log``: full, compact or summary. An existing
    ``train.h5`` is replaced only with ``force``; a run that stops early keeps its log and is returned with its status.
    ``physics``: mujoco (MuJoCo C) or warp (MuJoCo Warp, docs/warp.md)."""
    from cpgctl.engine.train import default_folder, train as run_training

    _check_log(log)
    _check_physics(physics)
    factory = _factory(progress)
    if isinstance(config, RunConfig):
        given = [k for k, v in dict(gait=gait, architecture=architecture, robot=robot, modulation=modulation,
                                     network=network, seed=seed, duration=duration).items() if v is not None]
        if given:
            raise ConfigError(f"config: a RunConfig is resolved already; give {', '.join(given)} to load_config")
        run = config
    else:
        run = load_run(gait, architecture, robot, network, config=config, modulation=modulation, seed=seed,
                       duration=duration)
    folder = Path(out) if out is not None else default_folder(run)
    steps = int(round(run.training.duration / run.network.dt))
    bar = factory(steps, f"train {run.gait.name}/{run.architecture.name} seed {run.training.seed}") if factory else None
    try:
        result = run_training(run, folder, force=force, progress=bar, log=log, physics=physics)
    finally:
        if bar is not None and hasattr(bar, "close"):
            bar.close()
    return TrainResult(folder, Path(result.path), result.status, result.steps, result.steps * run.network.dt,
                       result.summary, run)


def train_many(runs: list[tuple[RunConfig, PathLike]], *, force: bool = False, log: str = "full",
               progress: Progress = True, nthread: int | None = None, physics: str = "mujoco") -> list[TrainResult]:
    """Train several controllers at once, like :func:`train` for each: ``runs`` is a list of (RunConfig from
    :func:`load_config`, run folder); they run as physics batches (one robot config each) of ``nthread`` threads
    (default one per core). Every folder is checked before any training starts: one holding ``train.h5`` is
    refused unless ``force``. Returns one :class:`TrainResult` per run, in order; a run that stops keeps its log."""
    from cpgctl.engine.train import train_many as run_many

    _check_log(log)
    _check_physics(physics)
    factory = _factory(progress)
    items = []
    for k, item in enumerate(runs):
        if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], RunConfig)):
            raise ConfigError(f"runs[{k}]: must be a (RunConfig, run folder) pair, got {type(item).__name__}")
        items.append((item[0], Path(item[1])))
    if not force:
        for _, folder in items:
            if (folder / f"{runfolder.TRAIN}{runfolder.SUFFIX}").exists():
                raise RunExists(f"{folder / 'train.h5'} exists; use --force to replace it")
    from cpgctl.engine.batch import BATCH

    steps = [int(round(run.training.duration / run.network.dt)) for run, _ in items]
    total = sum(max(steps[k:k + BATCH]) for k in range(0, len(steps), BATCH))  # one batch after the other
    bar = factory(total, f"train {len(items)} runs") if factory and items else None
    try:
        results = run_many(items, force=force, progress=_Running(bar) if bar else None, log=log, nthread=nthread,
                           physics=physics)
    finally:
        if bar is not None and hasattr(bar, "close"):
            bar.close()
    return [TrainResult(folder, Path(r.path), r.status, r.steps, r.steps * run.network.dt, r.summary, run)
            for (run, folder), r in zip(items, results)]


class _Running:
    """Steps of batch after batch as one count: each batch's steps start again at 0."""

    def __init__(self, update):
        self.update, self.base, self.last = update, 0, -1

    def __call__(self, t: int) -> None:
        if t < self.last:
            self.base += self.last + 1
        self.last = t
        self.update(self.base + t)


def _folder_of(run) -> Path:
    if isinstance(run, (Run, TrainResult, ScenarioResult)):
        return Path(run.folder)
    if isinstance(run, (str, os.PathLike)):
        return Path(run)
    raise ConfigError(f"run: must be a run folder (a path, a Run or a TrainResult), got {type(run).__name__}")


def evaluate(run: Run | TrainResult | PathLike, kind: str, *, scenario: str | PathLike | None = None,
             delta: float | None = None, t_shift: float | None = None, duration: float | None = None,
             force: bool = False, log: str = "full", progress: Progress = True,
             physics: str = "mujoco") -> ScenarioResult:
    """Run one scenario (``kind``, one of SCENARIO_KINDS) on a trained run folder with frozen weights, like
    ``cpgctl evaluate KIND --run DIR``; writes ``DIR/<scenario name>.h5`` (``phase-shift.h5`` for the shipped one)
    and, when needed, the undisturbed ``DIR/reference.h5``. ``scenario``: a shipped name or YAML file of that kind;
    ``delta`` (s, 0 <= Delta < T), ``t_shift`` (s) and ``duration`` (s) override it. An existing scenario log is
    replaced only with ``force``. ``physics``: mujoco (MuJoCo C) or warp (MuJoCo Warp, docs/warp.md)."""
    from cpgctl.engine.evaluate import evaluate as run_scenario

    _check_log(log)
    _check_physics(physics)
    factory = _factory(progress)
    folder = _folder_of(run)
    result = run_scenario(folder, kind, scenario=scenario, delta=delta, t_shift=t_shift, duration=duration,
                          force=force, progress_factory=factory, log=log, physics=physics)
    return ScenarioResult(folder, Path(result.path), result.status, result.steps, result.summary,
                          result.reference_reused)


# --------------------------------------------------------------------------- sweeps
def sweep(spec: str | PathLike, out: PathLike | None = None, *, scheduler: str | None = None,
          workers: int | None = None, log: str = "summary", force: bool = False, progress: bool = True,
          physics: str = "mujoco") -> SweepFolder:
    """Train and evaluate every point of the sweep file ``spec`` (a YAML path or a shipped name) on Dask into
    ``out`` (default ``results/sweep/<sweep name>``), like ``cpgctl sweep run``; returns the folder, whose
    ``table`` has one row per point and scenario (a point that failed says why in its ``reason``). ``scheduler``:
    an existing Dask scheduler (tcp://HOST:PORT); ``workers``: processes of the local cluster (default one per
    core). A folder holding another sweep's table is refused unless ``force``. ``physics``: mujoco or warp (a
    worker trains the runs that share a robot model as one Warp batch)."""
    from cpgctl.studies.sweep import check_folder, load_sweep, run_sweep

    _check_log(log)
    _check_physics(physics)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"--workers: must be >= 1, got {workers}")
    if workers is not None and scheduler is not None:
        raise ConfigError("--workers: sizes the local cluster only; with --scheduler the cluster's own workers run the points")
    loaded = load_sweep(spec)
    folder = Path(out) if out is not None else Path("results/sweep") / loaded.name
    check_folder(loaded, folder, force)
    run_sweep(loaded, folder, scheduler=scheduler, workers=workers, force=force, log=log, progress=bool(progress),
              physics=physics)
    return SweepFolder(folder)


class SweepFolder:
    """A sweep folder opened for reading: its table (``results.parquet``) as a typed pandas DataFrame, and the run
    folder of each row. LogError (a CpgctlError) when the folder has no table."""

    def __init__(self, folder: PathLike):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise LogError(f"{self.folder}: no such sweep folder")
        read_table(self.folder)  # one line now, not at first use, when the table is missing

    @property
    def table(self):
        """One row per point and scenario (columns: docs guide/sweeps.md, "The table"): text as ``string`` (gait, architecture,
        scenario, status ... as ``category``), true/false as ``boolean``, numbers as ``float64``/``int64``."""
        return read_table(self.folder)

    def run(self, row) -> Run:
        """The run folder of a table row (a row, or its index in ``table``)."""
        value = row["run"] if hasattr(row, "__getitem__") and not isinstance(row, int) else self.table["run"].iloc[row]
        return open_run(self.folder / str(value))

    def __repr__(self) -> str:
        return f"SweepFolder('{self.folder}')"


def open_sweep(folder: PathLike) -> SweepFolder:
    """A sweep folder (:class:`SweepFolder`): ``open_sweep(dir).table`` is its results table as a DataFrame."""
    return SweepFolder(folder)


# --------------------------------------------------------------------------- run folders
class Run:
    """A run folder opened for reading. ``run.train``, ``run["phase-shift"]``, ``run["reference"]``: a log as an
    ``xarray.Dataset`` over its HDF5 file (dimensions time in seconds, sensor, joint, leg, cpg_state ...:
    ``cpgctl.store.labelled``), read lazily; ``run.logs``: the names of its logs; ``run.config``: its RunConfig."""

    def __init__(self, folder: PathLike):
        self.folder = Path(folder)
        if not self.folder.exists():
            raise LogError(f"{self.folder}: no such run folder")
        if not self.folder.is_dir():
            raise LogError(f"{self.folder}: is a file, not a run folder")
        if not self.logs:
            raise LogError(f"{self.folder}: not a run folder (no log in it; train one: cpgctl train --out {self.folder})")
        self._open: dict[str, tuple] = {}

    @property
    def logs(self) -> list[str]:
        """The logs of the folder by name: ``train``, ``reference``, scenario names; a log that did not complete
        as ``<name>.<status>`` (``train.diverged``)."""
        return sorted(p.name.removesuffix(runfolder.SUFFIX) for p in self.folder.glob(f"*{runfolder.SUFFIX}")
                      if not p.name.startswith("."))

    def path(self, name: str) -> Path:
        """The file of log ``name``; LogError naming the logs there when there is none."""
        path = self.folder / f"{name}{runfolder.SUFFIX}"
        if not path.is_file():
            raise LogError(f"{path}: no such log (logs in {self.folder}: {', '.join(self.logs) or 'none'})")
        return path

    def __getitem__(self, name: str):
        """Log ``name`` as an ``xarray.Dataset`` (opened once per file version)."""
        path = self.path(name)
        stat = path.stat()
        key = (stat.st_ino, stat.st_mtime_ns)
        held = self._open.get(name)
        if held is None or held[0] != key:
            self._open[name] = (key, open_dataset(path, name))
        return self._open[name][1]

    def __contains__(self, name: str) -> bool:
        return name in self.logs

    @property
    def train(self):
        """The training log ``train.h5`` as an ``xarray.Dataset``."""
        return self["train"]

    @property
    def config(self) -> RunConfig:
        """The resolved run config of its training (``train.h5``'s, else the newest partial training log's)."""
        path = runfolder.find_log(self.folder, runfolder.TRAIN)
        if path is None:
            raise LogError(f"{self.folder / 'train.h5'}: no such log (the folder's config travels with its training)")
        try:
            return RunConfig.from_json(runfolder.read_attrs(path)["config"])
        except (KeyError, ValueError):
            raise LogError(f"{path}: has no valid 'config' attribute") from None

    def status(self, name: str = "train") -> str | None:
        """The status of log ``name`` (complete, diverged, interrupted, failed), None if there is none."""
        return read_status(self.folder / f"{name}{runfolder.SUFFIX}")

    def summary(self, name: str = "train"):
        """The summary a complete log carries: a TrainSummary for ``train``, a ScenarioSummary for a scenario."""
        from cpgctl.analysis.summary import TrainSummary
        from cpgctl.engine.evaluate import ScenarioSummary

        path = self.path(name)
        text = runfolder.read_attrs(path).get("summary")
        if text is None:
            raise LogError(f"{path}: has no summary (status '{read_status(path)}')")
        return TrainSummary.from_json(text) if name == runfolder.TRAIN else ScenarioSummary.from_json(text, path)

    def close(self) -> None:
        """Close the HDF5 files of the Datasets handed out."""
        for _, dataset in self._open.values():
            dataset.close()
        self._open.clear()

    def __repr__(self) -> str:
        return f"Run('{self.folder}', logs={self.logs})"


def open_run(folder: PathLike) -> Run:
    """A run folder (:class:`Run`) for reading: ``open_run(dir).train`` is its training log as an xarray.Dataset."""
    return Run(folder)


# --------------------------------------------------------------------------- export
def export(run: Run | TrainResult | PathLike, out: PathLike | None = None, *, fmt: str = "netcdf",
           names: list[str] | None = None, force: bool = False) -> list[Path]:
    """Write the logs of a run folder for tools that do not read HDF5, like ``cpgctl export``: ``netcdf``, one
    ``<log>.nc`` per log (every variable, dimension and attribute of its Dataset); ``parquet`` or ``csv``, one
    ``<log>.<dimension>.<fmt>`` table per row dimension (``time``, ``weight_time``; a column per element) and the
    attributes as ``<log>.attrs.json``. ``out``: a folder (default ``DIR/export``); ``names``: the logs (default
    every complete one). Nothing is written when a file is there already, unless ``force``. Returns the files."""
    if fmt not in EXPORT_FORMATS:
        raise ConfigError(f"--format: must be one of {', '.join(EXPORT_FORMATS)}, got '{fmt}'")
    opened = run if isinstance(run, Run) else open_run(_folder_of(run))
    chosen = list(names) if names else [n for n in opened.logs if not runfolder.is_partial(Path(n + runfolder.SUFFIX))]
    for name in chosen:
        opened.path(name)  # every name is checked before anything is written
    target = Path(out) if out is not None else opened.folder / "export"
    if target.exists() and not target.is_dir():
        raise LogError(f"{target}: is a file, not a folder (--out: the folder to export into)")
    plans = [(name, target / name) for name in chosen]
    datasets = {name: opened[name] for name in chosen}
    existing = [p for name, stem in plans for p in export_paths(stem, fmt, datasets[name]) if p.exists()]
    if existing and not force:
        raise RunExists(f"{existing[0]} exists; use --force to replace it")
    runfolder.ensure_folder(target)
    written: list[Path] = []
    for name, stem in plans:
        if fmt == "netcdf":
            write_netcdf(datasets[name], export_paths(stem, fmt, datasets[name])[0])
            written.append(export_paths(stem, fmt, datasets[name])[0])
        else:
            written += write_tables(datasets[name], stem, fmt)
    return written


# --------------------------------------------------------------------------- analysis helpers
def roll_pitch_deg(quat):
    """Torso roll and pitch in degrees (two arrays) from quaternions (..., 4) in (w, x, y, z) order, as a log's
    ``robot/quat``: 0 for a level torso whatever its heading."""
    from cpgctl.analysis.summary import roll_pitch_deg as angles

    return angles(quat)


def cpg_periods(y, dt: float):
    """Mean period (s) of each Matsuoka CPG in ``y`` (time, n, 4; a log's ``motor_cpg/y``) sampled every ``dt`` s,
    from the upward crossings of its output u2 - u1."""
    from cpgctl.neuro.matsuoka import cpg_periods as periods

    return periods(y, dt)


def robustness_table(table):
    """A robustness sweep's table (``open_sweep(dir).table``, or its CSV read back) reduced to the rows and columns
    Fig. 11 draws: one row per point, seed and scenario, with its ``controller`` and ``speed`` retained."""
    from cpgctl.figures.fig11_robustness import reduce_table

    return reduce_table(table)


def robustness_stats(table):
    """Per scenario x controller of a :func:`robustness_table`: n and the mean with its 95 % CI (``_lo``,
    ``_hi``) of speed retained, the falls (Wilson interval), the gait phase error and the coherence."""
    from cpgctl.figures.fig11_robustness import stats

    return stats(table)


def robustness_controllers(names) -> list[str]:
    """The controllers of a :func:`robustness_stats` in Fig. 11's order (the paper's architectures, then variants)."""
    from cpgctl.figures.fig11_robustness import controllers_of

    return controllers_of(set(names))


def figure_11(table, folder: PathLike, fmt: str = "png") -> Path:
    """Draw Fig. 11 (robustness) from a :func:`robustness_table` into ``folder/fig11.<fmt>`` (and its caption,
    ``fig11.txt``); returns the file."""
    from cpgctl.figures.common import save
    from cpgctl.figures.fig11_robustness import figure_11 as draw

    return save(draw(table), Path(folder), "fig11", fmt)


def pose_error(p, p_target, legs=(3, 4, 5, 6)):
    """e(t) in degrees, (time,): the RMS over the coxa and femur of ``legs`` (1-6) of p(t) - p_target(t), as a
    scenario log's ``evaluation/error`` over fewer legs (``p``: ``control/p``, ``p_target``:
    ``evaluation/p_ref_shifted``; protocol §7)."""
    from cpgctl.analysis.metrics import pose_error as rms
    from cpgctl.engine.disturbance import leg_joints

    bad = [leg for leg in legs if leg not in range(1, 7)]
    if bad or not legs:
        raise ConfigError(f"legs: must be legs 1-6, got {list(legs)}")
    return rms(p, p_target, leg_joints(list(legs)))


def mean_last(values, time, last: float = FINAL_WINDOW) -> float:
    """The mean of ``values`` over the last ``last`` seconds of ``time`` (s); NaN for an empty record: a scenario's
    final error when ``values`` is its pose error."""
    from cpgctl.analysis.metrics import mean_last as mean

    return mean(values, time, last)


def recovery_time(error, time, t_shift: float, threshold: float, period: float | None = None) -> float:
    """Seconds after ``t_shift`` from which the pose ``error`` stays below ``threshold`` (degrees) to the end; NaN
    if it never does. With ``period`` (s) judged on the cycle: the error's RMS over one gait period (issue 12)."""
    from cpgctl.analysis import metrics

    if period is None:
        return metrics.recovery_time(error, time, t_shift, threshold)
    return metrics.cycle_recovery_time(error, time, t_shift, threshold, period)


def synchronisation_claims(final: dict, threshold: dict) -> dict[str, bool]:
    """Fig. 8's claims from the final errors ``final`` {(architecture, scenario kind): degrees} of the three
    architectures in the phase shift and the sensory cut, against ``threshold`` {kind: degrees}: self_fails_ps,
    circ_recovers_ps, circ_fails_sc, proposed_lowest_ps, proposed_lowest_sc (a tie is not lowest; a NaN error, a
    run that diverged, ranks highest). KeyError when a run is missing."""
    from cpgctl.analysis.claims import holds

    return holds(final, threshold)


def lowest_error(final: dict, kind: str) -> str | None:
    """The architecture with the strictly lowest final error in scenario ``kind`` of ``final`` (as
    :func:`synchronisation_claims`'); None for a tie."""
    from cpgctl.analysis.claims import lowest

    return lowest(final, kind)


def training_ok(sensory_min: float, extensor_min: float, flexor_min: float, net_speed: float, straightness: float,
                tripod_spread: float, tripod_antiphase: float) -> bool:
    """A tripod training good for the synchronisation study: its overlap minima within :data:`PAPER_OVERLAP` and
    walking (net speed >= 5 cm/s, in m/s; straightness >= 0.8; each tripod group's touch-downs within 30 deg and
    the groups >= 150 deg apart): the fields of a TrainSummary (``summary.overlap[kind].min``, ``net_speed`` ...)."""
    from cpgctl.analysis.claims import training_ok as ok

    return ok(sensory_min, extensor_min, flexor_min, net_speed, straightness, tripod_spread, tripod_antiphase)
