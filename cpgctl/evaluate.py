"""Synchronisation scenarios (Sec. V-C, Fig. 8; SPEC 7) on a trained run folder.

Protocol
--------
* **Frozen weights.** Every evaluation run uses eta = 0: the RBF weights are the trained ones
  and do not change.
* **Start state.** Every evaluation run (the reference and each scenario) starts from the same
  state: the trained weights *and* CPG states of ``train.h5``'s ``final_state`` (full
  precision), with the commanded angles p reset to the resting pose (``Modulation.p_rest``, the
  standing pose) and the robot reset to its standing pose (``Hexapod.reset``). The CPGs
  therefore start on their trained limit cycles, phase-locked among themselves, while the
  robot starts still and standing; the controller picks the walk up within a few cycles, long
  before t_shift. Resetting p and the robot (rather than restoring the final walking pose, which
  the training log does not hold in full: no velocities, no contacts) makes the start exactly
  reproducible from the log.
* **Reference** (the paper's p^force): an undisturbed run of that controller from that start
  state, written to ``DIR/reference.h5`` (kind ``reference``). It is derived data: made once per
  run folder and reused by every scenario, remade only when it is missing, not complete,
  shorter than the scenario, or made from another start (its ``fingerprint`` attribute hashes
  the run config, the start state, the robot model, the MuJoCo version and the source of the
  modules that compute the loop, so a retrained run or changed physics/controller code remakes
  it). It is written to a temporary file and renamed when complete, so two evaluations of the
  same folder never see half a reference.
* **Scenario.** The joints coxa(k), femur(k) of the forced legs (k in ``forced_legs``) replay
  the reference: after the controller step t their commanded angle p[t+1] is overwritten with
  p^ref(t+1 - Delta [t+1 >= t_shift]) (the reference log's ``control/p``, float64); the other
  legs stay under the controller. Delta > 0 delays the forced legs (they replay the reference
  Delta late); the config allows Delta >= 0 only, so an advance by A is given as Delta = T - A
  (e.g. 3T/4 for a T/4 advance; the reference is periodic after its start transient). Before
  t_shift the replay equals what the controller commands anyway (the loop is deterministic), so
  the pose error is 0 there by construction. For the
  sensory cut, leg k in ``cut_legs`` reads touch(k) = desc(k) = back(k) = 0 from t_shift on (the
  controller, including the touch gating of eq. 5, sees the cut sensors; the log's
  ``sensors/x`` holds what the controller saw).
* **Targets.** The logged d^e, d^f are the gait's targets on the training clock continued past
  the end of training (time t_train + t), i.e. in the phase the controller was trained to; with
  eta = 0 they have no effect on the run.
* **Pose error** e(t) (degrees): RMS over the coxa and femur joints of ``error_legs`` of
  p_j(t) - p^ref_j(t - Delta [t >= t_shift]) (``metrics.shifted_reference``, ``pose_error``).
  Summary: mean e over the last 20 s (after t_shift), the recovery time
  (``metrics.recovery_time`` with the scenario's threshold), and the mean e over the 5 s before
  t_shift (~0 by construction; a larger value means the reference does not match the run).

Each scenario writes ``DIR/<kind>.h5`` with the step datasets of ``train.h5`` (no weights),
``evaluation/error`` (T,) and ``evaluation/p_ref_shifted`` (T, 12), and its summary as the JSON
attribute ``summary``. An existing scenario log is only replaced with ``force``.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
import pandas as pd

from cpgctl import metrics
from cpgctl.config import SCENARIO_KINDS, ConfigError, RunConfig, ScenarioConfig, joint_names, load, validate
from cpgctl.controller import ControllerState, PhaseController
from cpgctl.hexapod import Hexapod
from cpgctl.log import LogError, LogWriter, load_arrays, open_log, read_status
from cpgctl.loop import STEP_SERIES, run_loop
from cpgctl.modulation import Modulation
from cpgctl.routing import leg_sensors, routing_matrix, unbound_joints
from cpgctl.targets import gait_events, targets
from cpgctl.train import TRAIN_LOG, check_free, log_attrs, read_state

REFERENCE_LOG = "reference.h5"
SCENARIOS = SCENARIO_KINDS
FINAL_WINDOW = metrics.FINAL_WINDOW
PRE_SHIFT_WINDOW = 5.0
"""Seconds before t_shift over which the pre-shift error is averaged (~0 by construction)."""
ARCHITECTURE_ORDER = ("self-sense", "circ-sense", "proposed")
"""Row order of the comparison table (Fig. 8 a, b, c); other names follow alphabetically."""
_FINGERPRINT_MODULES = ("controller", "grossberg", "hexapod", "loop", "matsuoka", "modulation", "rbf", "routing")
_TIME_EPS = 1e-9  # as metrics.shifted_reference: a step whose time is t_shift within rounding is shifted


ProgressFactory = Callable[[int, str], Callable[[int], None]]


# --------------------------------------------------------------------------- the disturbance
class ScenarioDisturbance:
    """SPEC 7 as a loop ``Disturbance``: forced joints replay ``p_target``, cut sensors read 0.

    p_target: (T, 12) commanded angles, row t = p^ref(t - Delta [t >= t_shift]); after the
    controller step t, p[t+1] of the forced joints is set to row t+1 (the last step's p[T] is
    not forced: nothing that is logged depends on it). Sensors ``cut_sensors`` read 0 from step
    ``cut_from`` on.
    """

    def __init__(self, p_target: np.ndarray, forced_joints: list[int], cut_sensors: list[int], cut_from: int):
        self.p_target = np.asarray(p_target, dtype=np.float64)
        self.forced = np.asarray(forced_joints, dtype=np.intp)
        self.cut = np.asarray(cut_sensors, dtype=np.intp)
        self.cut_from = int(cut_from)

    def sense(self, t: int, x: np.ndarray) -> np.ndarray:
        if self.cut.size and t >= self.cut_from:
            x = x.copy()
            x[self.cut] = 0.0
        return x

    def force(self, t: int, state: ControllerState) -> None:
        if self.forced.size and t + 1 < len(self.p_target):
            state.p[self.forced] = self.p_target[t + 1, self.forced]


def leg_joints(legs: list[int]) -> list[int]:
    """Joint indices coxa(k), femur(k) of the legs (k-1 and 6+k-1)."""
    return [k - 1 for k in legs] + [6 + k - 1 for k in legs]


def cut_sensor_indices(legs: list[int]) -> list[int]:
    """Sensor indices touch(k), desc(k), back(k) of the legs (k-1, 6+k-1, 12+k-1)."""
    return sorted(i for k in legs for i in leg_sensors(k))


def shift_start(time: np.ndarray, t_shift: float) -> int:
    """First step index whose time is >= t_shift (within rounding, as metrics.shifted_reference)."""
    return int(np.searchsorted(time, t_shift - _TIME_EPS, side="left"))


# --------------------------------------------------------------------------- inputs
@dataclass
class TrainedRun:
    """What an evaluation needs from a run folder."""

    folder: Path
    run: RunConfig
    attrs: dict
    final_state: ControllerState
    train_steps: int


def load_trained(run_dir: Path) -> TrainedRun:
    """The config, attributes and final state of a complete ``train.h5``; LogError (one line) otherwise."""
    folder = Path(run_dir)
    path = folder / TRAIN_LOG
    if not path.is_file():
        raise LogError(f"{path}: no such log (train the run first: cpgctl train --out {folder})")
    status = read_status(path)
    if status is None:
        raise LogError(f"{path}: not a readable HDF5 log")
    with open_log(path, kind="train") as f:
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        steps = int(f["time"].shape[0]) if "time" in f else 0
    if status != "complete":
        raise LogError(f"{path}: training is '{status}', not complete (retrain with cpgctl train --force)")
    try:
        run = RunConfig.from_json(attrs["config"])
    except (KeyError, ValueError):
        raise LogError(f"{path}: has no valid 'config' attribute") from None
    state = read_state(path, "final_state")
    return TrainedRun(folder, run, attrs, state, steps)


def resolve_scenario(kind: str, scenario: str | Path | None = None, delta: float | None = None,
                     t_shift: float | None = None, duration: float | None = None) -> ScenarioConfig:
    """The scenario config (shipped one of ``kind`` by default) with the command-line overrides applied."""
    if kind not in SCENARIOS:
        raise ConfigError(f"scenario kind '{kind}': must be one of {', '.join(SCENARIOS)}")
    base = load("scenario", scenario if scenario is not None else kind)
    source = f"scenario '{scenario if scenario is not None else kind}'"
    if base.kind != kind:
        raise ConfigError(f"{source}: is a '{base.kind}' scenario, not '{kind}'")
    overrides = {k: v for k, v in (("delta", delta), ("t_shift", t_shift), ("duration", duration)) if v is not None}
    if not overrides:
        return base
    return validate("scenario", {**base.model_dump(), **overrides}, f"{source} with the command-line options")


def start_state(trained: TrainedRun, modulation: Modulation) -> ControllerState:
    """The evaluation start: trained weights and CPG states, p at the resting pose."""
    state = trained.final_state.copy()
    state.p = modulation.p_rest.astype(np.float64).copy()
    return state


def make_controller(run: RunConfig, state: ControllerState) -> PhaseController:
    modulation = Modulation.from_robot(run.robot)
    return PhaseController(run.network, routing_matrix(run.architecture), modulation, state.copy())


def fingerprint(run: RunConfig, state: ControllerState, mjcf: str) -> str:
    """Hash of everything the reference run depends on (config, start state, model, code)."""
    h = hashlib.sha256()
    h.update(run.to_json().encode())
    for f in fields(state):
        a = np.ascontiguousarray(getattr(state, f.name), dtype=np.float64)
        h.update(f.name.encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    h.update(mjcf.encode())
    h.update(mujoco.__version__.encode())
    here = Path(__file__).resolve().parent
    for name in _FINGERPRINT_MODULES:
        src = here / f"{name}.py"
        h.update(name.encode())
        h.update(src.read_bytes() if src.is_file() else b"")
    return h.hexdigest()


def eval_targets(run: RunConfig, n_steps: int, train_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Gait targets on the training clock continued past its end (logged only; eta = 0)."""
    dt = run.network.dt
    return targets(gait_events(run.gait), (train_steps + np.arange(n_steps)) * dt)


def _close_progress(bar) -> None:
    if bar is not None and hasattr(bar, "close"):
        bar.close()


def _run_logged(trained: TrainedRun, path: Path, kind: str, attrs: dict, n_steps: int,
                disturbance: ScenarioDisturbance | None, progress_factory: ProgressFactory | None,
                desc: str, finish: Callable[[LogWriter, str, int], dict] | None = None) -> tuple[str, int, dict]:
    """One frozen-weight run from the evaluation start into a log; returns (status, steps, extra attrs)."""
    run = trained.run
    hexapod = Hexapod(run.robot)
    hexapod.reset()
    controller = make_controller(run, start_state(trained, Modulation.from_robot(run.robot)))
    d_e, d_f = eval_targets(run, n_steps, trained.train_steps)
    eta = np.zeros(n_steps)
    writer = LogWriter(path, kind, {**log_attrs(run, hexapod, {}), **attrs}, STEP_SERIES)
    bar = progress_factory(n_steps, desc) if progress_factory is not None else None
    status, steps, extra = "interrupted", 0, {}
    try:
        loop_status, steps = run_loop(hexapod, controller, d_e, d_f, eta, writer, None, disturbance, progress=bar)
        if finish is not None:
            writer.flush()
            extra = finish(writer, loop_status, steps)
        status = loop_status
    finally:
        _close_progress(bar)
        writer.close(status, **extra)
    return status, steps, extra


# --------------------------------------------------------------------------- reference
def reference_ok(path: Path, n_steps: int, fp: str) -> bool:
    """A complete reference of at least ``n_steps`` steps made from the same start (``fp``)."""
    if read_status(path) != "complete":
        return False
    try:
        with open_log(path, kind="reference") as f:
            return (
                str(f.attrs.get("fingerprint", "")) == fp
                and "control/p" in f
                and f["control/p"].shape[0] >= n_steps
            )
    except LogError:
        return False


def ensure_reference(trained: TrainedRun, n_steps: int,
                     progress_factory: ProgressFactory | None = None) -> tuple[np.ndarray, bool]:
    """p^ref (n_steps, 12), float64, from ``DIR/reference.h5``, making it if needed; (p_ref, reused)."""
    path = trained.folder / REFERENCE_LOG
    hexapod = Hexapod(trained.run.robot)
    state = start_state(trained, Modulation.from_robot(trained.run.robot))
    fp = fingerprint(trained.run, state, hexapod.mjcf_xml)
    reused = reference_ok(path, n_steps, fp)
    if not reused:
        dt = trained.run.network.dt
        tmp = path.with_name(f".{path.stem}.{os.getpid()}.part.h5")
        attrs = {
            "fingerprint": fp,
            "duration": n_steps * dt,
            "train_log": str(trained.folder / TRAIN_LOG),
            "train_created": str(trained.attrs.get("created", "")),
            "start": "final_state of train.h5, p at p_rest, robot standing; eta = 0, undisturbed",
        }
        try:
            status, steps, _ = _run_logged(
                trained, tmp, "reference", attrs, n_steps, None, progress_factory,
                f"reference {trained.run.architecture.name} seed {trained.run.training.seed}",
            )
            if status != "complete":
                raise LogError(
                    f"{path}: the undisturbed reference run {status} after {steps} steps "
                    f"({steps * dt:.1f} s); this controller cannot be evaluated"
                )
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
    arrays, _ = load_arrays(path, ["control/p"], kind="reference")
    return arrays["control/p"][:n_steps].astype(np.float64), reused


# --------------------------------------------------------------------------- scenario
@dataclass
class ScenarioResult:
    path: Path
    status: str
    steps: int
    summary: dict
    reference_reused: bool


def scenario_summary(error: np.ndarray, time: np.ndarray, scenario: ScenarioConfig, run: RunConfig,
                     status: str, unbound: list[str]) -> dict:
    """The numbers of SPEC 7 for one scenario log."""
    n0 = shift_start(time, scenario.t_shift)
    after = np.arange(len(time)) >= n0
    pre = (time >= scenario.t_shift - PRE_SHIFT_WINDOW - _TIME_EPS) & ~after
    complete = status == "complete"
    final = metrics.mean_last(error[after], time[after], FINAL_WINDOW) if complete and after.any() else float("nan")
    recovery = (
        metrics.cycle_recovery_time(error, time, scenario.t_shift, scenario.recovery_threshold, run.gait.period)
        if complete and after.any() else float("nan")
    )
    return {
        "scenario": scenario.kind,
        "scenario_name": scenario.name,
        "architecture": run.architecture.name,
        "gait": run.gait.name,
        "seed": run.training.seed,
        "status": status,
        "duration": float(len(time) * run.network.dt),
        "t_shift": scenario.t_shift,
        "delta": scenario.delta,
        "recovery_threshold": scenario.recovery_threshold,
        "forced_legs": list(scenario.forced_legs),
        "cut_legs": list(scenario.cut_legs),
        "error_legs": list(scenario.error_legs),
        "final_error": final,
        "recovery_time": recovery,
        "pre_shift_error": float(np.mean(error[pre])) if pre.any() else float("nan"),
        "peak_error": float(np.max(error[after])) if after.any() else float("nan"),
        "unbound_joints": unbound,
    }


def evaluate(run_dir: Path, kind: str, scenario: str | Path | None = None, delta: float | None = None,
             t_shift: float | None = None, duration: float | None = None, force: bool = False,
             progress_factory: ProgressFactory | None = None) -> ScenarioResult:
    """Run one synchronisation scenario on a trained run folder; writes ``DIR/<scenario name>.h5``
    (``phase-shift.h5``, ``sensory-cut.h5`` for the shipped ones)."""
    sc = resolve_scenario(kind, scenario, delta, t_shift, duration)
    trained = load_trained(run_dir)
    run = trained.run
    path = trained.folder / f"{sc.name}.h5"
    check_free(path, force)
    dt = run.network.dt
    n_steps = int(round(sc.duration / dt))
    time = np.arange(n_steps) * dt
    check_hexapod = Hexapod(run.robot)
    if trained.attrs.get("mjcf") not in (None, check_hexapod.mjcf_xml):
        warnings.warn(f"{trained.folder / TRAIN_LOG}: the robot model differs from the one it was trained on", stacklevel=2)

    p_ref, reused = ensure_reference(trained, n_steps, progress_factory)
    p_target = metrics.shifted_reference(p_ref, time, sc.t_shift, sc.delta, dt)
    n0 = shift_start(time, sc.t_shift)
    cut = cut_sensor_indices(sc.cut_legs)
    disturbance = ScenarioDisturbance(p_target, leg_joints(sc.forced_legs), cut, n0)
    error_joints = leg_joints(sc.error_legs)
    names = joint_names()
    unbound = [names[j] for j in unbound_joints(routing_matrix(run.architecture), cut)] if cut else []

    attrs = {
        "t_shift": sc.t_shift,
        "delta": sc.delta,
        "forced_legs": np.asarray(sc.forced_legs, dtype=np.int64),
        "cut_legs": np.asarray(sc.cut_legs, dtype=np.int64),
        "error_legs": np.asarray(sc.error_legs, dtype=np.int64),
        "recovery_threshold": sc.recovery_threshold,
        "scenario": json.dumps(sc.model_dump(mode="json"), sort_keys=True),
        "train_log": str(trained.folder / TRAIN_LOG),
        "train_created": str(trained.attrs.get("created", "")),
        "train_mjcf_matches": trained.attrs.get("mjcf") == check_hexapod.mjcf_xml,
        "reference_log": str(trained.folder / REFERENCE_LOG),
        "reference_fingerprint": fingerprint(run, start_state(trained, Modulation.from_robot(run.robot)),
                                             check_hexapod.mjcf_xml),
    }
    for key in ("cpgctl_version",):
        if key in trained.attrs:
            attrs[f"train_{key}"] = trained.attrs[key]
    holder: dict = {}

    def finish(writer: LogWriter, status: str, steps: int) -> dict:
        p = writer.file["control/p"][()].astype(np.float64)
        err = metrics.pose_error(p, p_target[:steps], error_joints)
        writer.write("evaluation/error", err, units="degrees", joints=np.asarray(error_joints))
        writer.write("evaluation/p_ref_shifted", p_target[:steps], units="degrees")
        summary = scenario_summary(err, time[:steps], sc, run, status, unbound)
        holder["summary"] = summary
        return {"summary": json.dumps(summary)}

    status, steps, _ = _run_logged(
        trained, path, kind, attrs, n_steps, disturbance, progress_factory,
        f"{kind} {run.architecture.name} seed {run.training.seed}", finish,
    )
    return ScenarioResult(path, status, steps, holder["summary"], reused)


# --------------------------------------------------------------------------- reports
def _fmt(v: float, unit: str = "") -> str:
    return "nan" if v is None or not np.isfinite(v) else f"{v:.2f}{unit}"


def format_scenario_summary(s: dict) -> list[str]:
    """Two or three readable lines of a scenario summary."""
    legs = "legs " + ",".join(str(k) for k in s.get("error_legs", []))
    head = (
        f"{s['scenario']}: {s['gait']}/{s['architecture']} seed {s['seed']}, Delta {s['delta']:.4g} s "
        f"from t = {s['t_shift']:.4g} s, {s['duration']:.4g} s run ({s['status']})"
    )
    err = (
        f"pose error (deg RMS, {legs}): before the shift {s['pre_shift_error']:.2g}, "
        f"peak {_fmt(s['peak_error'])}, final (last {FINAL_WINDOW:.0f} s) {_fmt(s['final_error'])}"
    )
    rec = s["recovery_time"]
    if rec is None or not np.isfinite(rec):
        rec_line = f"recovery (error < {s['recovery_threshold']:.3g} deg to the end): never"
    else:
        rec_line = f"recovery (error < {s['recovery_threshold']:.3g} deg to the end): {rec:.2f} s after the shift"
    if s.get("unbound_joints"):
        rec_line += f"; joints without sensory entrainment: {', '.join(s['unbound_joints'])}"
    return [head, err, rec_line]


COMPARE_COLUMNS = ["scenario", "scenario_name", "architecture", "gait", "seed", "delta", "duration",
                   "final_error", "recovery_time", "pre_shift_error"]


def scenario_logs(folder: Path) -> list[Path]:
    """The scenario logs of a run folder (any scenario name), shipped kinds' order first."""
    found = []
    for path in sorted(Path(folder).glob("*.h5")):
        try:
            with open_log(path) as f:
                kind = f.attrs.get("kind")
        except LogError:
            continue
        if kind in SCENARIOS:
            found.append((SCENARIOS.index(kind), path.stem != kind, path.stem, path))
    return [p for *_, p in sorted(found)]


def compare_table(run_dirs: list[Path]) -> pd.DataFrame:
    """One row per scenario log x run folder, ordered by scenario, architecture, gait, seed."""
    rows = []
    for run_dir in run_dirs:
        folder = Path(run_dir)
        found = False
        for path in scenario_logs(folder):
            found = True
            with open_log(path) as f:
                text = f.attrs.get("summary")
                status = read_status(path)
            if text is None:
                raise LogError(f"{path}: status '{status}', has no summary (rerun it with --force)")
            s = json.loads(text)
            rows.append({c: s.get(c) for c in COMPARE_COLUMNS})
        if not found:
            raise LogError(f"{folder}: no scenario logs (run cpgctl evaluate phase-shift --run {folder})")
    table = pd.DataFrame(rows, columns=COMPARE_COLUMNS)
    if table.empty:
        return table
    order = {name: i for i, name in enumerate(ARCHITECTURE_ORDER)}
    table["_s"] = table["scenario"].map({k: i for i, k in enumerate(SCENARIOS)})
    table["_a"] = table["architecture"].map(lambda a: order.get(a, len(order)))
    table = table.sort_values(["_s", "scenario_name", "_a", "architecture", "gait", "seed"]).drop(columns=["_s", "_a"])
    for col in ("delta", "duration", "final_error", "recovery_time", "pre_shift_error"):
        table[col] = table[col].astype(float)
    return table.reset_index(drop=True)
