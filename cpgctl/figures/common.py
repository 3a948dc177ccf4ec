"""What every figure module shares: finding the logs in run folders, reading slices of them,
the paper's colours, panel letters, and saving a figure with its caption.

Figures come from logs alone: nothing here simulates. A 400 s training log holds
40 000 rows per series, so readers take only the datasets and row ranges a figure needs.
"""

from __future__ import annotations

import functools
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from cpgctl.store import runfolder
from cpgctl.config import SCENARIO_KINDS
from cpgctl.store.log import LogError, decode_attrs, open_log, read_dataset
from cpgctl.store.table import RESULTS

#: Log name of each kind inside a run folder (``<name>.h5``; a partial ``<name>.<status>.h5`` when
#: no complete one is there, drawn with its status in the caption).
LOG_NAMES = {kind: kind for kind in (runfolder.TRAIN, runfolder.REFERENCE, *SCENARIO_KINDS)}

#: The paper's colours: extensor blue, flexor green (Fig. 3, Fig. 5).
EXT = "tab:blue"
FLEX = "tab:green"
#: One colour per leg 1..6 (Fig. 4 weight trajectories).
LEG_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")
#: One colour per architecture (Fig. 8).
ARCH_COLOURS = {"self-sense": "tab:orange", "circ-sense": "tab:purple", "proposed": "tab:blue"}
#: The paper's order of the gaits (Fig. 3, Fig. 4).
GAITS = ("tripod", "caterpillar", "ripple")

STYLE = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "savefig.dpi": 150,
}


# --------------------------------------------------------------------------- run folders
@dataclass
class Run:
    """One run folder and the logs found in it (kind -> path)."""

    folder: Path
    logs: dict[str, Path] = field(default_factory=dict)

    def has(self, kind: str) -> bool:
        return kind in self.logs

    def attrs(self, kind: str) -> dict:
        """The attributes of one of its logs (strings decoded)."""
        return runfolder.read_attrs(self.logs[kind], kind)

    def check_scenario(self, kind: str, figure: str) -> dict:
        """The attributes of its scenario log ``kind``, checked by :func:`check_panel_log`."""
        return check_panel_log(self.folder, self.logs[kind], figure)


def check_panel_log(folder: Path, path: Path, figure: str, gait: str = "tripod") -> dict:
    """The attributes of a scenario log drawn in a panel; LogError naming the log when it is not of
    ``gait`` (the panels compare the architectures of one gait) or was made from another training
    than the folder's train.h5."""
    attrs = runfolder.read_attrs(path)
    runfolder.check_identity(path, attrs, gait=gait, what=f"a panel of figure {figure}")
    train = runfolder.log_path(folder, runfolder.TRAIN)
    if train.is_file():
        runfolder.check_scenario_of_training(path, attrs, runfolder.read_attrs(train))
    return attrs


def find_runs(dirs) -> list[Run]:
    """The run folders with the logs each holds; LogError (one line) for a folder that is not there."""
    runs = []
    for d in dirs:
        folder = Path(d)
        if not folder.is_dir():
            raise LogError(f"{folder}: no such run folder")
        logs = {kind: path for kind, name in LOG_NAMES.items() if (path := runfolder.find_log(folder, name))}
        runs.append(Run(folder, logs))
    return runs


def as_runs(dirs) -> list[Run]:
    """Run folders given as paths or as :class:`Run` (what :func:`find_runs` returns)."""
    return [d if isinstance(d, Run) else find_runs([d])[0] for d in dirs]


def with_log(runs: list[Run], kind: str) -> list[Run]:
    return [r for r in runs if r.has(kind)]


def read(path: Path, names: list[str], rows: slice | np.ndarray | None = None, kind: str | None = None) -> dict:
    """Datasets ``names`` of a log, only ``rows`` (along axis 0) of the time series; attrs under 'attrs'.

    A missing dataset raises LogError naming the file and the dataset.
    """
    out: dict = {}
    with open_log(path, kind) as f:
        for name in names:
            if name not in f:
                raise LogError(f"{path}: has no dataset '{name}'")
            out[name] = read_dataset(f, name, rows)
        out["attrs"] = decode_attrs(f.attrs)
    return out


def n_rows(path: Path, name: str = "time") -> int:
    with open_log(path) as f:
        if name not in f:
            raise LogError(f"{path}: has no dataset '{name}'")
        return int(f[name].shape[0])


def run_config(attrs: dict) -> dict:
    """The resolved RunConfig stored in a log (JSON attribute 'config')."""
    if "config" not in attrs:
        raise LogError("log has no 'config' attribute")
    return json.loads(attrs["config"])


def rows_between(t0: float, t1: float, dt: float, total: int) -> slice:
    """Row range of times [t0, t1) (seconds) clipped to the log."""
    a = int(np.clip(np.floor(t0 / dt + 1e-9), 0, total))
    b = int(np.clip(np.ceil(t1 / dt - 1e-9), a, total))
    return slice(a, b)


# --------------------------------------------------------------------------- output
def output_folder(runs: list[Run]) -> Path:
    """Where a figure from several run folders (or from none) goes: ``<parent>/figures`` for the
    deepest folder that holds all the run folders, or the only run folder's ``figures``; the first
    run folder's ``figures`` when the folders share no parent but the file-system root."""
    folders = [r.folder.resolve() for r in runs]
    if len(folders) == 1:
        return runs[0].folder / "figures"
    common = Path(os.path.commonpath(folders))
    if common == Path(common.anchor):
        return runs[0].folder / "figures"
    return common / "figures"


def set_caption(fig: Figure, caption: str) -> Figure:
    """Attach the figure's caption (one paragraph); :func:`save` writes it beside the file."""
    fig.cpgctl_caption = " ".join(caption.split())
    return fig


def caption_of(fig: Figure) -> str:
    return getattr(fig, "cpgctl_caption", "")


def save(fig: Figure, folder: Path, name: str, fmt: str) -> Path:
    """Write ``folder/name.fmt`` with the caption in its metadata, and the caption as ``name.txt``
    (each under a temporary name, renamed into place)."""
    runfolder.ensure_folder(folder)
    caption = caption_of(fig)
    path = folder / f"{name}.{fmt}"
    tmp = folder / f".{name}.{os.getpid()}.tmp.{fmt}"
    title = f"cpgctl {name}"
    metadata = {
        "png": {"Title": title, "Description": caption, "Software": "cpgctl (matplotlib)"},
        "pdf": {"Title": title, "Subject": caption},
        "svg": {"Title": title, "Description": caption},
    }[fmt]
    try:
        with matplotlib.rc_context(STYLE):
            fig.savefig(tmp, format=fmt, metadata=metadata, bbox_inches="tight")
        os.replace(tmp, path)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise LogError(f"{path}: cannot be written ({err.strerror or err})") from None
    runfolder.write_text(folder / f"{name}.txt", caption + "\n")
    return path


def new_figure(width: float, height: float) -> Figure:
    """A Figure not registered with pyplot (no global state); call inside :func:`styled` builders."""
    return Figure(figsize=(width, height), layout="constrained")


def styled(builder):
    """Run a figure builder under the project's rc style (artists read rcParams when created)."""

    @functools.wraps(builder)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(STYLE):
            return builder(*args, **kwargs)

    return wrapper


def panel(ax, letter: str, title: str | None = None, x: float = -0.02, y: float = 1.02, **title_kw) -> None:
    """The paper's panel letter '(a)': with ``title``, as the start of a left-aligned title; without,
    at the top left of the Axes."""
    if title is not None:
        ax.set_title(f"$\\bf{{({letter})}}$ {title}", loc="left", **title_kw)
        return
    ax.text(x, y, f"({letter})", transform=ax.transAxes, fontweight="bold", va="bottom", ha="right")


def status_note(attrs: dict) -> str:
    """' (log status: diverged)' for a log that did not complete, else ''."""
    status = attrs.get("status", "complete")
    status = "interrupted" if status == "running" else status
    return "" if status == "complete" else f" (log status: {status})"


def table_path(path) -> Path | None:
    """The sweep table that ``path`` names (a .csv / .parquet file, or a folder holding results.parquet),
    or None when it names none (a run folder)."""
    path = Path(path)
    if path.is_file() and path.suffix in (".csv", ".parquet"):
        return path
    if path.is_dir() and (path / f"{RESULTS}.parquet").is_file():
        return path / f"{RESULTS}.parquet"
    return None
