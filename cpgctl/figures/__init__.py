"""The paper's figures, drawn from run logs alone (nothing here simulates).

One module per figure; each has ``plot_*(ax, arrays...)`` functions that draw on an Axes and a
``figure_N(dirs) -> Figure`` builder that reads the logs it needs (only the datasets and row
ranges it needs) and attaches the caption. :func:`draw` is what ``cpgctl plot`` calls.

Where the files go (each ``figN.<fmt>`` with its caption beside it as ``figN.txt`` and in the file's
metadata):

* figures of one training run — 2 (the model and a rendered frame), 5 (motor binding), 6 (overlap) —
  into ``DIR/figures/`` of every run folder DIR holding a ``train.h5``; ``--video`` writes
  ``DIR/figures/walk.mp4`` beside them;
* figures of several runs — 4 (one row per gait found), 8 (one curve per architecture found) — and the
  figures that need no log — 1, 3, 7 — into ``figures/`` of the deepest folder that holds all the given
  run folders (``results/figures/`` for ``cpgctl plot results/*``), or of the run folder itself when
  one is given. Figure 2 without any training log (panels a, b of the shipped model) goes there too.
"""

from __future__ import annotations

from contextlib import ExitStack
from dataclasses import dataclass
from importlib import import_module
from pathlib import Path

from cpgctl.config import ConfigError
from cpgctl.figures.common import Run, find_runs, output_folder, save, table_path, with_log
from cpgctl.store.log import LogError
from cpgctl.store.runfolder import FolderLock
from cpgctl.store.schema import FIGURE_LEVELS


@dataclass(frozen=True)
class Figure:
    """One figure of the registry: its number, its module (``figure_N`` builds it) and what it is drawn from:
    ``runs`` (run folders; ``needs`` names the logs it needs where it needs some) or ``sweep`` (a sweep folder
    or its .csv / .parquet table; the module's ``draw_table`` draws it)."""

    number: str
    module: str
    source: str = "runs"
    needs: str | None = None


REGISTRY: dict[str, Figure] = {f.number: f for f in (
    Figure("1", "fig1_architecture"),
    Figure("2", "fig2_robot"),
    Figure("3", "fig3_gaits"),
    Figure("4", "fig4_sensory_binding", needs="a training log (train.h5)"),
    Figure("5", "fig5_motor_binding", needs="a training log (train.h5)"),
    Figure("6", "fig6_overlap", needs="a training log (train.h5)"),
    Figure("7", "fig7_connectivity"),
    Figure("8", "fig8_synchronisation", needs="scenario logs (phase-shift.h5 or sensory-cut.h5)"),
    Figure("9", "fig9_long_synchronisation",
           needs="long scenario logs (phase-shift-long.h5, sensory-cut-long.h5, ...-lead.h5)"),
    Figure("10", "fig10_synchronisation_study", source="sweep", needs="a synchronisation study's sweep table"),
    Figure("11", "fig11_robustness", source="sweep", needs="a robustness study's sweep table"),
    Figure("12", "fig12_frequency_adaptation", source="sweep", needs="a frequency study's sweep table"),
)}
"""All 12 figures: 1-9 from run folders, 10-12 from sweeps."""
FIGURES = tuple(n for n, f in REGISTRY.items() if f.source == "runs")
"""The figures drawn from run folders (``cpgctl plot DIR`` draws every one whose logs are there)."""
SWEEP_FIGURES = tuple(n for n, f in REGISTRY.items() if f.source == "sweep")


def _module(n: str):
    """The module of figure n (imported on demand: rendering loads MuJoCo's GL)."""
    return import_module(f"cpgctl.figures.{REGISTRY[n].module}")


def _builder(n: str):
    """The figure_N function of figure n."""
    return getattr(_module(n), f"figure_{n}")


def figure_number(f) -> str:
    """A figure as the user named it ('4', 'fig4', 'Figure 4') as its number ('4')."""
    return str(f).strip().lower().removeprefix("fig").removeprefix("ure").strip()


def _normalise(figures) -> list[str]:
    if figures is None:
        return list(FIGURES)
    out = []
    for f in figures:
        name = figure_number(f)
        if name not in FIGURES:
            raise ConfigError(f"--figure: unknown figure '{f}' (one of {', '.join(FIGURES)}; "
                              f"{', '.join(SWEEP_FIGURES)} from a sweep folder or table)")
        if name not in out:
            out.append(name)
    return out


def available(runs: list[Run], n: str) -> bool:
    """Whether the logs figure n needs are among the runs."""
    if n in ("4", "5", "6"):
        return bool(with_log(runs, "train"))
    if n == "8":
        return bool(with_log(runs, "phase-shift") or with_log(runs, "sensory-cut"))
    if n == "9":
        from cpgctl.figures.fig9_long_synchronisation import available as long_available

        return long_available(runs)
    return True


def plot(dirs, figures=(), fmt: str = "png", video: bool = False, train=(), scenario_log: Path | None = None) -> list[Path]:
    """What ``cpgctl plot`` draws: the figures of run folders (:func:`draw`), or those of sweep folders or tables
    (:func:`draw_sweeps`) when ``dirs`` name sweeps. Returns the paths written."""
    figures = list(figures or ())
    for given in [*train, *([scenario_log] if scenario_log else [])]:
        if not Path(given).exists():
            raise LogError(f"{given}: no such file or folder (--train / --scenario-log: a log of frequency adaptation)")
    tables = [d for d in dirs if table_path(d) is not None]
    if tables or any(figure_number(f) in SWEEP_FIGURES for f in figures):
        if len(tables) != len(dirs):
            where = next(d for d in dirs if table_path(d) is None)
            raise LogError(f"{where}: figure 10, 11 or 12 is drawn from a sweep folder (with results.parquet) or its "
                           f".csv / .parquet table; give only those (figures 1 to 9: run folders)")
        if video or any(figure_number(f) not in SWEEP_FIGURES for f in figures):
            raise ConfigError("--figure: a sweep folder or table draws figure 10 (a synchronisation study), 11 (a "
                              "robustness study) or 12 (a frequency study) only" + (" (no --video)" if video else ""))
        return draw_sweeps(dirs, figures, fmt, train, scenario_log)
    if train or scenario_log:
        raise ConfigError("--train, --scenario-log: only for figure 12, drawn from a frequency sweep folder or table")
    return draw(dirs, figures=figures or None, fmt=fmt, video=video)


def sweep_figure(table: Path) -> str:
    """The figure a sweep table draws: 12 (a frequency study), 11 (robustness) or 10 (synchronisation)."""
    if _module("12").is_frequency_table(table):
        return "12"
    return "11" if _module("11").is_robustness_table(table) else "10"


def draw_sweeps(dirs, figures=(), fmt: str = "png", train=(), scenario_log: Path | None = None) -> list[Path]:
    """Figures 10-12 from sweep folders or tables, each into ``figures/`` beside its table."""
    if fmt not in ("png", "pdf", "svg"):
        raise ConfigError(f"--format: must be png, pdf or svg, got '{fmt}'")
    written = []
    for d in dirs:
        n = sweep_figure(table_path(d))
        kind = {"10": "synchronisation", "11": "robustness", "12": "frequency"}[n]
        if figures and {figure_number(f) for f in figures} != {n}:
            raise ConfigError(f"--figure: {d} is a {kind} study table: it draws figure {n}")
        if (train or scenario_log) and n != "12":
            raise ConfigError(f"--train, --scenario-log: only for figure 12; {d} is a {kind} study table")
        module = _module(n)
        if n == "12":
            written.append(module.draw_table(d, fmt, list(train), scenario_log))
        elif n == "11":
            written.append(module.draw_table(table_path(d), fmt))
        else:
            written.append(module.draw_table(d, fmt))
    return written


def draw(dirs, figures=None, fmt: str = "png", video: bool = False, into: Path | None = None) -> list[Path]:
    """Draw the figures (all whose logs are present, or those named in ``figures``) from run folders.

    Returns the paths written (figure files and the video). A figure named in ``figures`` whose logs
    are missing raises LogError; a run folder that does not exist raises LogError; an unknown figure
    name or format raises ConfigError. ``into``: the folder of the figures of several runs (default
    :func:`output_folder`); the figures of one training go to its folder all the same.
    """
    if fmt not in ("png", "pdf", "svg"):
        raise ConfigError(f"--format: must be png, pdf or svg, got '{fmt}'")
    runs = find_runs(dirs)
    if not runs:
        raise LogError("no run folders given")
    wanted = _normalise(figures)
    explicit = figures is not None
    common = output_folder(runs) if into is None else Path(into)
    trained = with_log(runs, "train")
    written: list[Path] = []
    with ExitStack() as locks:  # one writer per output folder, locked before its first figure
        out = _locking(locks)
        _draw(runs, wanted, explicit, common, trained, fmt, video, written, out)
    return written


def _locking(stack: ExitStack):
    held: set[Path] = set()

    def out(folder: Path) -> Path:
        if folder not in held:
            stack.enter_context(FolderLock(folder))
            held.add(folder)
        return folder

    return out


def _draw(runs, wanted, explicit, common, trained, fmt, video, written, out) -> None:
    for n in wanted:
        low = [r for r in trained if r.attrs("train").get("log_level", "full") not in FIGURE_LEVELS.get(n, (None,))]
        if low and n in FIGURE_LEVELS:
            if explicit:
                raise LogError(f"figure {n} needs training logs made with --log {' or '.join(FIGURE_LEVELS[n])}; "
                               f"{low[0].logs['train']} is at '{low[0].attrs('train')['log_level']}'")
            continue
        if not available(runs, n):
            if explicit:
                where = ", ".join(str(r.folder) for r in runs)
                raise LogError(f"figure {n} needs {REGISTRY[n].needs}; none in {where}")
            continue
        build = _builder(n)
        if n in ("2", "5", "6") and trained:
            for run in trained:
                written.append(save(build([run]), out(run.folder / "figures"), f"fig{n}", fmt))
        else:
            written.append(save(build(runs), out(common), f"fig{n}", fmt))
    if video:
        if not trained:
            raise LogError(f"--video needs a training log (train.h5); none in {', '.join(str(r.folder) for r in runs)}")
        from cpgctl.figures.fig2_robot import write_walk_video

        for run in trained:
            written.append(write_walk_video(run, out(run.folder / "figures") / "walk.mp4"))
        from cpgctl.figures.render import scenario_videos  # robustness scenarios: their world, the damaged leg

        for run in runs:
            written.extend(scenario_videos(run.folder, out(run.folder / "figures")))
